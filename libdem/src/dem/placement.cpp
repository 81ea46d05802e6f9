#include "grains/dem/placement.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <sstream>

#include "grains/contact/validation.h"

namespace grains::dem {

namespace {

std::string fmt(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string box_text(const Vec3& lo, const Vec3& hi) {
  std::ostringstream o;
  o << "min = [" << lo.x() << ", " << lo.y() << ", " << lo.z() << "], max = [" << hi.x() << ", " << hi.y() << ", " << hi.z()
    << "]";
  return o.str();
}

}  // namespace

std::array<long, 3> Placer::key(const Vec3& x) const {
  return {static_cast<long>(std::floor((x.x() - lo_.x()) / cell_)), static_cast<long>(std::floor((x.y() - lo_.y()) / cell_)),
          static_cast<long>(std::floor((x.z() - lo_.z()) / cell_))};
}

bool Placer::free(const Vec3& x, double r) const {
  const auto k = key(x);
  for (long a = -1; a <= 1; ++a)
    for (long b = -1; b <= 1; ++b)
      for (long c = -1; c <= 1; ++c) {
        auto it = cells_.find({k[0] + a, k[1] + b, k[2] + c});
        if (it == cells_.end()) continue;
        for (const auto& [y, s] : it->second)
          if ((x - y).squaredNorm() < (r + s) * (r + s)) return false;
      }
  return true;
}

void Placer::place(World& w, const std::vector<PolySuperellipsoid>& shapes, const PlacementOptions& o,
                   std::mt19937_64& rng) {
  const Vec3 lo = o.lo, hi = o.hi;
  const bool lattice = o.layout == PlacementOptions::Layout::Lattice;
  std::vector<std::size_t> order(shapes.size());
  std::iota(order.begin(), order.end(), 0);
  std::vector<double> rad(shapes.size());
  std::vector<std::uint32_t> ids(shapes.size());
  for (std::size_t k = 0; k < shapes.size(); ++k) {
    ids[k] = w.add_shape(shapes[k], o.initial_scale);
    rad[k] = w.shapes()[ids[k]].bounding_radius();
  }
  if (!lattice)
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return rad[a] > rad[b]; });
  double rmax = 0;
  for (double r : rad) rmax = std::max(rmax, r);
  if (cells_.empty()) {
    cell_ = std::max(2 * rmax, 1e-9);
    lo_ = lo;
  }
  // Mesh walls (at their t = 0 pose): a grain's bounding ball (exact radius about the mass
  // centre, so conservative for any orientation) must not reach any facet, so a container
  // filled from a region that crosses its facets starts without facet overlaps. With
  // `inside`, the centre must also lie inside that closed mesh (the region may then be the
  // container's bounding box: the parts of it outside the container stay empty).
  const Wall* container = nullptr;
  if (!o.inside.empty()) {
    for (const Wall& W : w.walls())
      if (W.kind == Wall::Kind::Mesh && W.mesh && W.name == o.inside) container = &W;
    if (!container) throw PlacementError("inside", "no mesh wall named '" + o.inside + "'");
    if (const std::size_t open = container->mesh->open_edges())
      throw PlacementError("inside", "mesh wall '" + o.inside + "' is not closed (" + std::to_string(open) +
                                         " facet edges are not shared by exactly two facets): inside needs a watertight mesh");
  }
  // -1: the position is fine; -2: outside the container; else the mesh wall it touches.
  auto reject = [&](const Vec3& x, double r) -> int {
    if (container && !container->mesh->contains(container->to_mesh(x))) return -2;
    if (o.overlap) return -1;  // grains may start in the facets too
    for (std::size_t m = 0; m < w.walls().size(); ++m) {
      const Wall& W = w.wall(m);
      if (W.kind == Wall::Kind::Mesh && W.mesh && !W.mesh->ball_clear(W.to_mesh(x), r)) return static_cast<int>(m);
    }
    return -1;
  };
  auto region_text = [&] { return "region " + box_text(lo, hi); };
  std::int64_t outside = 0, on_facets = 0;  // rejections, for the error messages
  int facet_wall = -1;                     // the mesh wall of the last facet rejection
  auto why = [&] {
    std::string s;
    if (on_facets) s += std::to_string(on_facets) + " touched mesh wall '" + w.wall(facet_wall).name + "'";
    if (outside) s += (s.empty() ? "" : ", ") + std::to_string(outside) + " lay outside mesh wall '" + o.inside + "'";
    return s;
  };
  const auto& dims = o.lattice;
  const long sites = dims[0] * dims[1] * dims[2];
  long site = 0;  // lattice: the next site to try (sites rejected for the meshes are skipped)
  for (std::size_t n = 0; n < order.size(); ++n) {
    const std::size_t k = order[n];
    const double r = rad[k];
    Vec3 pos;
    if (lattice) {
      const Vec3 d = (hi - lo).cwiseQuotient(Vec3(dims[0], dims[1], dims[2]));
      for (;; ++site) {
        if (site >= sites)
          throw PlacementError("lattice", "only " + std::to_string(n) + " of " + std::to_string(order.size()) +
                                              " particles fit on the " + std::to_string(sites) + " lattice sites of the " +
                                              region_text() + " (of the sites tried, " + why() +
                                              "; give a region inside the container, more sites or fewer particles)");
        const long i = site % dims[0], j = (site / dims[0]) % dims[1], l = site / (dims[0] * dims[1]);
        pos = lo + Vec3((i + 0.5) * d.x(), (j + 0.5) * d.y(), (l + 0.5) * d.z());
        const int m = reject(pos, r);
        if (m == -1) break;
        if (m == -2) ++outside;
        else ++on_facets, facet_wall = m;
      }
      ++site;
    } else {
      if (!((hi - lo).minCoeff() > 2 * r))
        throw PlacementError("region", "a particle of bounding radius " + fmt(r) + " does not fit in the region");
      bool placed = false;
      outside = on_facets = 0;
      for (std::int64_t a = 0; a < o.attempts; ++a) {
        for (int c = 0; c < 3; ++c) pos[c] = std::uniform_real_distribution<double>(lo[c] + r, hi[c] - r)(rng);
        if (!o.overlap && !free(pos, r)) continue;
        if (const int m = reject(pos, r); m != -1) {
          if (m == -2) ++outside;
          else ++on_facets, facet_wall = m;
          continue;
        }
        placed = true;
        break;
      }
      if (!placed)
        throw PlacementError("placement", "could not place particle " + std::to_string(n + 1) + " of " +
                                              std::to_string(order.size()) + " in the " + region_text() +
                                              " without overlap in " + std::to_string(o.attempts) + " attempts" +
                                              (outside || on_facets ? " (of them " + why() + ")" : std::string()) +
                                              " (lower the count, volume fraction or initial_scale, or raise max_attempts)");
      cells_[key(pos)].emplace_back(pos, r);
    }
    // Orientation is world <- principal; without a random one the shape axes are the
    // world's, so the principal frame is undone.
    const Quat qp = o.random_orientation ? contact::validation::random_rotation(rng)
                                         : Quat(w.shapes()[ids[k]].principal_to_shape);
    const std::size_t idx = w.add_particle(ids[k], o.material, pos, qp);
    w.particles().v[idx] = o.velocity;
  }
}

}  // namespace grains::dem
