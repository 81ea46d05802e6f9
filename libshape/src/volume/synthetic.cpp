#include "grains/volume/synthetic.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <random>

#include "grains/shape/bounds.h"
#include "grains/shape/mass_properties.h"
#include "grains/shape/random_rotation.h"
#include "image.h"

namespace grains::volume {
namespace {

// Signed distance estimate from shape-frame point p to the surface (positive outside):
// G = F^(e2/2) is homogeneous of degree 1, so to first order d = (G - 1) / |grad G| =
// |p| (1 - 1/G) (p/|p| . n). Good within a voxel of the surface, which is all it is used for.
double distance_estimate(const PolySuperellipsoid& s, const Vec3& p) {
  const double r = p.norm();
  if (r == 0) return -s.max_radius();
  const double G = std::pow(s.inside_outside(p), s.e2() / 2);
  if (!(G > 0)) return -r;
  const Vec3 n = s.normal(p);
  return r * (1 - 1 / G) * std::max(0.05, p.dot(n) / r);
}

}  // namespace

LabelVolume voxelise(const std::vector<SyntheticGrain>& grains, const std::array<std::int64_t, 3>& dims,
                     const Vec3& spacing, const Vec3& origin, const VoxeliseOptions& o) {
  LabelVolume v;
  v.resize(dims);
  v.spacing = spacing;
  v.origin = origin;
  const std::size_t n = static_cast<std::size_t>(v.voxels());
  std::vector<float> grey(n, 0.f), best(n, 0.f);
  std::vector<std::uint32_t> owner(n, 0);
  const int ss = std::max(1, o.supersample);
  const double h = spacing.maxCoeff();
  for (const auto& g : grains) {
    const Mat3 R = g.orientation.normalized().toRotationMatrix();
    const Aabb box = aabb(g.shape, R, Vec3::Zero());
    std::array<std::int64_t, 3> lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((g.centre[a] + box.min[a] - origin[a]) / spacing[a])) - 1);
      hi[a] = std::min<std::int64_t>(dims[a] - 1, static_cast<std::int64_t>(std::ceil((g.centre[a] + box.max[a] - origin[a]) / spacing[a])) + 1);
    }
    for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i) {
          const Vec3 x = v.position(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
          const Vec3 p = R.transpose() * (x - g.centre);
          const double d = distance_estimate(g.shape, p);
          double occ;
          if (d > h) {
            continue;
          } else if (d < -h) {
            occ = 1;
          } else {
            int in = 0;
            for (int a = 0; a < ss; ++a)
              for (int b = 0; b < ss; ++b)
                for (int c = 0; c < ss; ++c) {
                  const Vec3 off((a + 0.5) / ss - 0.5, (b + 0.5) / ss - 0.5, (c + 0.5) / ss - 0.5);
                  const Vec3 q = R.transpose() * (x + off.cwiseProduct(spacing) - g.centre);
                  in += g.shape.inside_outside(q) < 1;
                }
            occ = static_cast<double>(in) / (ss * ss * ss);
          }
          if (occ <= 0) continue;
          const std::size_t idx = static_cast<std::size_t>(v.index(i, j, k));
          grey[idx] = std::min(1.f, grey[idx] + static_cast<float>(occ));
          if (occ > best[idx]) best[idx] = static_cast<float>(occ), owner[idx] = g.label;
        }
  }
  detail::gaussian_blur(grey, dims, o.blur_sigma);
  if (o.noise_sigma > 0) {
    std::mt19937_64 rng(o.seed);
    std::normal_distribution<float> N(0.f, static_cast<float>(o.noise_sigma));
    for (auto& x : grey) x += N(rng);
  }
  for (std::int64_t k = 0; k < dims[2]; ++k)
    for (std::int64_t j = 0; j < dims[1]; ++j)
      for (std::int64_t i = 0; i < dims[0]; ++i) {
        const std::size_t idx = static_cast<std::size_t>(v.index(i, j, k));
        if (grey[idx] < 0.5f) continue;
        if (owner[idx]) {
          v.labels[idx] = owner[idx];
          continue;
        }
        // Solid by blur alone: the owner with the largest occupancy among the neighbours.
        float top = 0;
        std::uint32_t lab = 0;
        for (int c = -1; c <= 1; ++c)
          for (int b = -1; b <= 1; ++b)
            for (int a = -1; a <= 1; ++a) {
              const std::int64_t ii = i + a, jj = j + b, kk = k + c;
              if (ii < 0 || jj < 0 || kk < 0 || ii >= dims[0] || jj >= dims[1] || kk >= dims[2]) continue;
              const std::size_t q = static_cast<std::size_t>(v.index(ii, jj, kk));
              if (owner[q] && best[q] > top) top = best[q], lab = owner[q];
            }
        v.labels[idx] = lab;
      }
  return v;
}

SyntheticSpecimen make_specimen(const SpecimenOptions& o) {
  std::mt19937_64 rng(o.voxelise.seed * 0x9E3779B97F4A7C15ull + 17);
  std::uniform_real_distribution<double> U(0, 1);
  SyntheticSpecimen s;
  const Vec3 spacing = Vec3::Constant(o.voxel_size);
  const Vec3 size(o.dims[0] * o.voxel_size, o.dims[1] * o.voxel_size, o.dims[2] * o.voxel_size);
  const Vec3 origin = Vec3::Zero();
  const Vec3 lo_edge = origin - 0.5 * spacing, hi_edge = lo_edge + size;  // outer faces of the image
  std::vector<double> radius;  // bounding radii about the geometric centres
  int failures = 0;
  while ((o.grains <= 0 || static_cast<int>(s.grains.size()) < o.grains) && failures < o.attempts) {
    // Shape: sorted semi-axes 1 >= b >= c >= min_aspect, octant asymmetry, exponents.
    double b = o.min_aspect + (1 - o.min_aspect) * U(rng), c = o.min_aspect + (1 - o.min_aspect) * U(rng);
    if (c > b) std::swap(b, c);
    const double ax[3] = {1, b, c};
    std::array<double, 6> r{};
    for (int a = 0; a < 3; ++a) {
      const double t = o.asymmetry * (2 * U(rng) - 1);
      r[2 * a] = ax[a] * (1 + t);
      r[2 * a + 1] = ax[a] * (1 - t);
    }
    const double e1 = o.e_min + (o.e_max - o.e_min) * U(rng), e2 = o.e_min + (o.e_max - o.e_min) * U(rng);
    PolySuperellipsoid unit(r, e1, e2);
    const double d_target =
        o.voxels_per_diameter * o.voxel_size * (1 + o.diameter_spread * (2 * U(rng) - 1));
    const double scale = d_target / std::cbrt(6 * mass_properties(unit).volume / M_PI);
    for (auto& x : r) x *= scale;
    SyntheticGrain g;
    g.shape = PolySuperellipsoid(r, e1, e2);
    g.orientation = random_rotation(rng);
    const double rb = bounding_radius(g.shape, Vec3::Zero());
    const Mat3 R = g.orientation.toRotationMatrix();
    int partner = -1;
    if (!s.grains.empty() && U(rng) < o.touching) {
      // Touching: the new grain's support point along -n meets the partner's along n.
      partner = static_cast<int>(std::uniform_int_distribution<std::size_t>(0, s.grains.size() - 1)(rng));
      const auto& P = s.grains[partner];
      const Mat3 RP = P.orientation.toRotationMatrix();
      std::normal_distribution<double> N(0, 1);
      const Vec3 nvec = Vec3(N(rng), N(rng), N(rng)).normalized();
      const Vec3 sp = P.centre + RP * P.shape.support(RP.transpose() * nvec);
      const Vec3 sg = R * g.shape.support(R.transpose() * -nvec);
      g.centre = sp - sg;
    } else {
      for (int a = 0; a < 3; ++a) {
        const double m = o.allow_cut ? 0.0 : rb + o.voxel_size;
        g.centre[a] = lo_edge[a] + m + (size[a] - 2 * m) * U(rng);
      }
    }
    bool ok = true;
    const Aabb box = aabb(g.shape, R, Vec3::Zero());
    g.cut_by_border = false;
    for (int a = 0; a < 3; ++a) {
      const bool cut = g.centre[a] + box.min[a] < lo_edge[a] + o.voxel_size || g.centre[a] + box.max[a] > hi_edge[a] - o.voxel_size;
      g.cut_by_border = g.cut_by_border || cut;
      if (g.centre[a] < lo_edge[a] || g.centre[a] > hi_edge[a]) ok = false;
    }
    if (g.cut_by_border && !o.allow_cut) ok = false;
    for (std::size_t i = 0; ok && i < s.grains.size(); ++i) {
      if (static_cast<int>(i) == partner) continue;
      if ((s.grains[i].centre - g.centre).norm() < radius[i] + rb + o.voxel_size) ok = false;
    }
    if (!ok) {
      ++failures;
      continue;
    }
    g.label = static_cast<std::uint32_t>(s.grains.size() + 1);
    s.grains.push_back(g);
    radius.push_back(rb);
  }
  s.volume = voxelise(s.grains, o.dims, spacing, origin, o.voxelise);
  s.volume.path = "<synthetic>";
  return s;
}

library::Library truth_library(const SyntheticSpecimen& s) {
  library::Library lib;
  lib.info = {{"generator", "synthetic specimen"},
              {"dims", s.volume.dims},
              {"voxel_size", {s.volume.spacing.x(), s.volume.spacing.y(), s.volume.spacing.z()}},
              {"origin", {s.volume.origin.x(), s.volume.origin.y(), s.volume.origin.z()}}};
  for (const auto& g : s.grains) {
    library::Particle p;
    p.id = "label-" + std::to_string(g.label);
    p.source = "synthetic";
    p.label = g.label;
    p.shape = g.shape;
    p.pose.centre = g.centre;
    p.pose.orientation = g.orientation.normalized();
    p.properties = library::properties_of(g.shape);
    p.descriptors["cut_by_border"] = g.cut_by_border;
    lib.particles.push_back(std::move(p));
  }
  return lib;
}

SyntheticGrain grain_from_particle(const library::Particle& p) {
  SyntheticGrain g;
  g.label = p.label ? static_cast<std::uint32_t>(*p.label) : 0;
  g.shape = p.shape;
  g.centre = p.pose.centre;
  g.orientation = p.pose.orientation;
  return g;
}

namespace {

Vec3 mass_centre_world(const PolySuperellipsoid& s, const Vec3& c, const Eigen::Quaterniond& q) {
  return c + q.toRotationMatrix() * mass_properties(s).mass_centre;
}

// Major axis (world) of a posed solid's second moments, and the middle / major axis ratio.
Vec3 major_axis(const PolySuperellipsoid& s, const Eigen::Quaterniond& q, double* ratio) {
  const Mat3 I = mass_properties(s).inertia;
  const Mat3 C = 0.5 * I.trace() * Mat3::Identity() - I;  // second moments about the mass centre
  Eigen::SelfAdjointEigenSolver<Mat3> es(C);
  *ratio = std::sqrt(std::max(0.0, es.eigenvalues()[1]) / std::max(1e-300, es.eigenvalues()[2]));
  return q.toRotationMatrix() * es.eigenvectors().col(2);
}

}  // namespace

RecoveryScore score_recovery(const SyntheticGrain& t, const library::Particle& p, int samples, unsigned seed) {
  RecoveryScore g;
  const double vt = mass_properties(t.shape).volume, vf = mass_properties(p.shape).volume;
  g.volume_error = (vf - vt) / vt;
  const double d_eq = std::cbrt(6 * vt / M_PI);
  g.centre_error = (mass_centre_world(p.shape, p.pose.centre, p.pose.orientation) -
                    mass_centre_world(t.shape, t.centre, t.orientation)).norm() / d_eq;
  double rt = 0, rf = 0;
  const Vec3 at = major_axis(t.shape, t.orientation, &rt), af = major_axis(p.shape, p.pose.orientation, &rf);
  g.axis_error_deg = rt > 0.9 ? std::nan("") : std::acos(std::min(1.0, std::abs(at.dot(af)))) * 180 / M_PI;
  const Mat3 Rt = t.orientation.toRotationMatrix(), Rf = p.pose.orientation.toRotationMatrix();
  const Aabb bt = aabb(t.shape, Rt, Vec3::Zero()), bf = aabb(p.shape, Rf, Vec3::Zero());
  const Vec3 lo = (t.centre + bt.min).cwiseMin(p.pose.centre + bf.min);
  const Vec3 hi = (t.centre + bt.max).cwiseMax(p.pose.centre + bf.max);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(0, 1);
  int both = 0, either = 0;
  for (int i = 0; i < samples; ++i) {
    const Vec3 x = lo + Vec3(U(rng), U(rng), U(rng)).cwiseProduct(hi - lo);
    const bool in_t = t.shape.inside_outside(Rt.transpose() * (x - t.centre)) < 1;
    const bool in_f = p.shape.inside_outside(Rf.transpose() * (x - p.pose.centre)) < 1;
    both += in_t && in_f;
    either += in_t || in_f;
  }
  g.iou = either ? static_cast<double>(both) / either : 0;
  return g;
}

}  // namespace grains::volume
