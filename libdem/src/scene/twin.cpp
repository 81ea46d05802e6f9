// The digital twin's placement (grains/scene/twin.h): a CT library's grains at their poses.
#include "grains/scene/twin.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "grains/dem/relax.h"
#include "grains/dem/world.h"

namespace grains::dem {

std::vector<TwinGrain> twin_grains(const library::Library& lib, const std::string& file, double scale) {
  if (lib.particles.empty()) throw std::invalid_argument(file + ": the library has no particles");
  if (!(scale > 0) || !std::isfinite(scale)) throw std::invalid_argument(file + ": scale must be a positive number");
  std::vector<TwinGrain> out;
  out.reserve(lib.particles.size());
  for (std::size_t k = 0; k < lib.particles.size(); ++k) {
    const library::Particle& p = lib.particles[k];
    const std::string where = file + ": particles[" + std::to_string(k) + "] (id \"" + p.id + "\")";
    if (!p.label)
      throw std::invalid_argument(
          where + ": key label: missing: placement = \"poses\" needs every grain's pose in one specimen frame, i.e. a "
                  "library from grains ct (each particle has its CT label); a library from grains fit holds each "
                  "grain in its own scan's frame and a generated one holds none");
    if (p.source != lib.particles[0].source)
      throw std::invalid_argument(where + ": key source: \"" + p.source + "\" differs from particles[0]'s \"" +
                                  lib.particles[0].source +
                                  "\": placement = \"poses\" needs every grain's pose in one specimen frame (one volume)");
    TwinGrain g;
    g.shape = p.shape;
    if (scale != 1) {
      auto r = p.shape.radii();
      for (double& v : r) v *= scale;
      g.shape = PolySuperellipsoid(r, p.shape.e1(), p.shape.e2());
    }
    g.centre = scale * p.pose.centre;
    g.orientation = p.pose.orientation.normalized();
    g.label = *p.label;
    out.push_back(g);
  }
  return out;
}

std::pair<Vec3, Vec3> twin_extent(const std::vector<TwinGrain>& grains) {
  Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
  for (const TwinGrain& g : grains) {
    const Mat3 R = g.orientation.toRotationMatrix();
    for (int a = 0; a < 3; ++a) {
      const Vec3 n = Vec3::Unit(a);
      hi[a] = std::max(hi[a], g.centre[a] + (R * g.shape.support(R.transpose() * n))[a]);
      lo[a] = std::min(lo[a], g.centre[a] + (R * g.shape.support(-(R.transpose() * n)))[a]);
    }
  }
  return {lo, hi};
}

std::size_t place_twin(World& w, const std::vector<TwinGrain>& grains, std::uint32_t material, double initial_scale) {
  const std::size_t first = w.particles().size();
  for (const TwinGrain& g : grains) {
    const std::uint32_t id = w.add_shape(g.shape, initial_scale);
    const ShapeEntry& e = w.shapes()[id];
    // The mass centre sits where the full-size shape has it; scaling (expansion from shrunk
    // grains) is about it, so the grains grow back into their scanned places.
    const Mat3 R = g.orientation.toRotationMatrix();
    const Vec3 x = g.centre + R * e.unit.mass_centre;
    // Particle orientation is world <- principal = (world <- shape) (shape <- principal).
    const Quat q(Mat3(R * e.principal_to_shape));
    w.add_particle(id, material, x, q.normalized());
  }
  return first;
}

std::string twin_note(World& w, const std::string& scene, const std::vector<TwinBlock>& blocks) {
  w.compute_forces(PhaseLists{});
  const OverlapReport r = largest_overlap(w);
  std::size_t grains = 0;
  std::string libs;
  for (const TwinBlock& b : blocks) {
    grains += b.grains->size();
    libs += (libs.empty() ? "" : ", ") + b.library;
  }
  auto who = [&](std::int64_t id) {
    std::string s = "particle " + std::to_string(id);
    for (const TwinBlock& b : blocks)
      if (id >= static_cast<std::int64_t>(b.first) && id < static_cast<std::int64_t>(b.first + b.grains->size()))
        s += " (label " + std::to_string((*b.grains)[static_cast<std::size_t>(id) - b.first].label) + ")";
    return s;
  };
  std::ostringstream o;
  o.precision(3);
  o << scene << ": " << grains << " grains placed at their poses from " << libs << "; largest initial overlap " << r.relative
    << " d_eq";
  if (r.a >= 0) o << " (depth " << r.depth << ", " << who(r.a) << " and " << (r.b >= 0 ? who(r.b) : "wall " + r.wall) << ")";
  return o.str();
}

}  // namespace grains::dem
