// Synthetic specimens (truth known) and the per-grain steps: label boxes, border and size
// filters, the background label, sub-voxel surfaces, voxel descriptors (Sand Atlas definitions).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "grains/fit/fit.h"
#include "grains/io/scan.h"
#include "grains/shape/mass_properties.h"
#include "grains/volume/ct.h"
#include "grains/volume/grains.h"
#include "grains/volume/synthetic.h"

using namespace grains;
using namespace grains::volume;

namespace {

SyntheticGrain one_grain(const PolySuperellipsoid& s, const Vec3& c, const Eigen::Quaterniond& q = Eigen::Quaterniond::Identity()) {
  SyntheticGrain g;
  g.label = 1;
  g.shape = s;
  g.centre = c;
  g.orientation = q;
  return g;
}

// RMS and max true distance (in voxels) of surface vertices from the grain's exact surface.
std::pair<double, double> surface_error(const GrainSurface& s, const SyntheticGrain& g, double h) {
  const Mat3 R = g.orientation.toRotationMatrix();
  double sum = 0, mx = 0;
  const fit::SurfaceDistance distance(g.shape);  // one sampling of the surface for every vertex
  for (const auto& x : s.vertices) {
    const double d = std::abs(distance(R.transpose() * (x - g.centre))) / h;
    sum += d * d;
    mx = std::max(mx, d);
  }
  return {std::sqrt(sum / s.vertices.size()), mx};
}

}  // namespace

TEST(Synthetic, SpecimenLabelsMatchTheTruth) {
  SpecimenOptions o;
  o.dims = {72, 72, 72};
  o.voxels_per_diameter = 16;
  o.grains = 14;
  o.touching = 0.6;
  const SyntheticSpecimen s = make_specimen(o);
  ASSERT_GE(s.grains.size(), 10u);
  const auto boxes = label_boxes(s.volume);
  ASSERT_EQ(boxes.size(), s.grains.size());
  std::size_t touching = 0;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const auto& g = s.grains[i];
    ASSERT_EQ(boxes[i].label, g.label);
    EXPECT_FALSE(g.cut_by_border);
    // Partial volumes, blur and noise move the segmented volume by little (convex grains lose
    // a little to the blur).
    const double vt = mass_properties(g.shape).volume;
    EXPECT_NEAR(boxes[i].voxels / vt, 1.0, 0.05) << "label " << g.label;
    const Vec3 c = s.volume.position(boxes[i].lo[0], boxes[i].lo[1], boxes[i].lo[2]) + boxes[i].first / boxes[i].voxels;
    const Vec3 mc = g.centre + g.orientation.toRotationMatrix() * mass_properties(g.shape).mass_centre;
    EXPECT_LT((c - mc).norm(), 0.2) << "label " << g.label;  // voxels
  }
  // Touching grains share voxel faces.
  const auto& v = s.volume;
  for (std::int64_t k = 0; k < v.dims[2]; ++k)
    for (std::int64_t j = 0; j < v.dims[1]; ++j)
      for (std::int64_t i = 0; i + 1 < v.dims[0]; ++i) {
        const auto a = v.at(i, j, k), b = v.at(i + 1, j, k);
        touching += a && b && a != b;
      }
  EXPECT_GT(touching, 20u);
  // Deterministic in the seed.
  EXPECT_EQ(make_specimen(o).volume.labels, s.volume.labels);
  o.voxelise.seed = 2;
  EXPECT_NE(make_specimen(o).volume.labels, s.volume.labels);
}

TEST(Grains, BordersSmallLabelsAndBackground) {
  LabelVolume v;
  v.resize({30, 20, 20}, 7);  // background 7
  auto fill = [&](std::uint32_t l, std::array<std::int64_t, 3> lo, std::array<std::int64_t, 3> hi) {
    for (std::int64_t k = lo[2]; k <= hi[2]; ++k)
      for (std::int64_t j = lo[1]; j <= hi[1]; ++j)
        for (std::int64_t i = lo[0]; i <= hi[0]; ++i) v.labels[v.index(i, j, k)] = l;
  };
  fill(0, {3, 3, 3}, {10, 10, 10});   // label 0 is a grain here
  fill(5, {0, 5, 5}, {6, 12, 12});    // overlaps label 0's box corner, touches x = 0
  fill(9, {27, 8, 8}, {28, 9, 9});    // 8 voxels
  fill(4, {14, 4, 4}, {25, 15, 15});
  const auto boxes = label_boxes(v, 7);
  ASSERT_EQ(boxes.size(), 4u);
  EXPECT_EQ(boxes[0].label, 0u);
  EXPECT_TRUE(boxes[2].cut_by_border);  // label 5
  EXPECT_EQ(boxes[2].lo[0], 0);
  EXPECT_FALSE(boxes[1].cut_by_border);  // label 4
  EXPECT_EQ(boxes[1].voxels, 12 * 12 * 12);
  EXPECT_EQ(boxes[3].voxels, 8);
  CtOptions o;
  o.background = 7;
  o.min_voxels = 20;
  o.threads = 1;
  o.fit.starts = 1;
  const CtResult r = ct_library(v, o);
  EXPECT_EQ(r.labels, 4u);
  EXPECT_EQ(r.small, 1u);
  EXPECT_EQ(r.small_labels, std::vector<std::uint32_t>{9});
  EXPECT_EQ(r.cut, 1u);
  EXPECT_EQ(r.cut_labels, std::vector<std::uint32_t>{5});
  ASSERT_EQ(r.library.particles.size() + r.failures.size(), 2u);
  for (const auto& p : r.library.particles) EXPECT_TRUE(*p.label == 0 || *p.label == 4);
  // Kept on request, and flagged.
  o.include_cut = true;
  const CtResult k = ct_library(v, o);
  EXPECT_EQ(k.cut, 1u);
  ASSERT_EQ(k.library.particles.size() + k.failures.size(), 3u);
  for (const auto& p : k.library.particles)
    EXPECT_EQ(p.descriptors.at("voxels").at("cut_by_border").get<bool>(), *p.label == 5) << *p.label;
}

TEST(Grains, SurfaceIsSubVoxel) {
  // One rounded grain, 20 voxels across, no noise: the smoothed, volume-kept surface lies
  // within a small fraction of a voxel of the exact one; the raw staircase does not.
  const PolySuperellipsoid shape({10, 8, 7, 9, 6, 7.5}, 0.8, 1.2);
  VoxeliseOptions vo;
  vo.noise_sigma = 0;
  vo.blur_sigma = 0;
  const SyntheticGrain g = one_grain(shape, Vec3(22.3, 21.7, 20.2), Eigen::Quaterniond(0.9, 0.2, -0.3, 0.1).normalized());
  const LabelVolume v = voxelise({g}, {44, 44, 42}, Vec3(1, 1, 1), Vec3::Zero(), vo);
  const auto boxes = label_boxes(v);
  ASSERT_EQ(boxes.size(), 1u);
  const GrainSurface smooth = grain_surface(v, boxes[0]);
  SurfaceOptions raw;
  raw.sigma = 0;
  raw.preserve_volume = false;
  const GrainSurface stairs = grain_surface(v, boxes[0], raw);
  const auto [rms_s, max_s] = surface_error(smooth, g, 1.0);
  const auto [rms_r, max_r] = surface_error(stairs, g, 1.0);
  EXPECT_LT(rms_s, 0.15);
  EXPECT_LT(max_s, 0.5);
  EXPECT_LT(rms_s, 0.7 * rms_r);
  // Volume kept: the surface encloses the voxel count.
  EXPECT_NEAR(std::abs(fit::mesh_volume(smooth.vertices, smooth.triangles)) / boxes[0].voxels, 1.0, 2e-3);
  // Decimated (topology kept): fewer vertices, still closed, still sub-voxel, volume kept.
  SurfaceOptions few;
  few.max_vertices = smooth.vertices.size() / 3;
  const GrainSurface dec = grain_surface(v, boxes[0], few);
  EXPECT_LT(dec.vertices.size(), smooth.vertices.size() / 2);
  EXPECT_TRUE(io::make_scan(dec.vertices, dec.triangles, "decimated").closed);
  EXPECT_LT(surface_error(dec, g, 1.0).first, 0.2);
  EXPECT_NEAR(std::abs(fit::mesh_volume(dec.vertices, dec.triangles)) / boxes[0].voxels, 1.0, 2e-3);
  // Bounded memory: the surface was made inside the grain's box.
  for (const auto& x : smooth.vertices)
    for (int a = 0; a < 3; ++a) {
      EXPECT_GT(x[a], boxes[0].lo[a] - 1.0);
      EXPECT_LT(x[a], boxes[0].hi[a] + 1.0);
    }
}

TEST(Grains, VoxelDescriptorsOfKnownShapes) {
  // Partial-volume voxelisation only (no blur, no noise): what is checked is the definitions.
  VoxeliseOptions vo;
  vo.noise_sigma = 0;
  vo.blur_sigma = 0;
  // A sphere 24 voxels across: sphericity ~1, axes equal, convexity ~1.
  {
    const SyntheticGrain g = one_grain(PolySuperellipsoid::sphere(12), Vec3(20.2, 20.4, 19.9));
    const LabelVolume v = voxelise({g}, {41, 41, 41}, Vec3(0.5, 0.5, 0.5) * 2, Vec3::Zero(), vo);
    const auto b = label_boxes(v)[0];
    const GrainSurface s = grain_surface(v, b);
    const double hull = 0.99 * b.voxels;  // a stand-in: convexity is V / hull by definition
    const VoxelDescriptors d = voxel_descriptors(v, b, s, hull);
    EXPECT_NEAR(d.equivalent_diameter / 24, 1.0, 0.01);
    EXPECT_NEAR(d.sphericity, 1.0, 0.03);
    EXPECT_NEAR(d.L / d.S, 1.0, 0.01);
    EXPECT_NEAR(d.convexity, 1 / 0.99, 1e-12);
  }
  // An ellipsoid 12 : 8 : 5 (semi-axes), tilted, with spacing 0.5: axis ratios recovered.
  {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.6, Vec3(1, 2, 3).normalized()));
    const SyntheticGrain g = one_grain(PolySuperellipsoid::ellipsoid(6, 4, 2.5), Vec3(7.1, 6.9, 7.2), q);
    const LabelVolume v = voxelise({g}, {29, 29, 29}, Vec3(0.5, 0.5, 0.5), Vec3::Zero(), vo);
    const auto b = label_boxes(v)[0];
    const VoxelDescriptors d = voxel_descriptors(v, b, grain_surface(v, b), 0);
    EXPECT_NEAR(d.volume / (4.0 / 3 * M_PI * 6 * 4 * 2.5), 1.0, 0.02);
    EXPECT_NEAR(d.elongation, 4.0 / 6, 0.02);
    EXPECT_NEAR(d.flatness, 2.5 / 4, 0.02);
    EXPECT_NEAR(d.L * d.I * d.S, std::pow(d.equivalent_diameter, 3), 1e-9 * d.volume);
    EXPECT_GT(std::abs(d.axes.col(0).dot(q * Vec3::UnitX())), 0.999);
    // A true ellipsoid: the same-volume ellipsoid of its moment ratios is itself.
    EXPECT_NEAR(d.L / 12, 1.0, 0.02);
    EXPECT_EQ(d.convexity, 0);  // no hull given
  }
}

// The Sand Atlas tables: our definitions reproduce their identities, and our descriptors of
// synthetic rounded grains fall inside the range the real sands span.
TEST(Grains, DescriptorsPlausibleAgainstSandAtlas) {
  const std::string dir = std::string(GRAINS_SHARED_DIR) + "/data/sand_atlas_descriptors/";
  double min_sph = 1, min_cvx = 1, min_el = 1, min_fl = 1;
  std::size_t rows = 0;
  for (const char* f : {"ottawa-0000008.csv", "hostun-0000005.csv", "caicos-0000001.csv"}) {
    std::ifstream in(dir + f);
    if (!in) GTEST_SKIP() << "no " << dir << f;
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::vector<double> c;
      std::stringstream ss(line);
      std::string cell;
      while (std::getline(ss, cell, ',')) c.push_back(std::stod(cell));
      ASSERT_GE(c.size(), 10u);
      const double V = c[1], D = c[2], L = c[3], I = c[4], S = c[5];
      // Their columns obey the definitions docs/ct.md states.
      EXPECT_NEAR(D, std::cbrt(6 * V / M_PI), 1e-9 * D);
      EXPECT_NEAR(L * I * S, D * D * D, 1e-9 * D * D * D);
      EXPECT_NEAR(c[8], S / I, 1e-9);
      EXPECT_NEAR(c[9], I / L, 1e-9);
      min_sph = std::min(min_sph, c[6]), min_cvx = std::min(min_cvx, c[7]);
      min_el = std::min(min_el, c[9]), min_fl = std::min(min_fl, c[8]);
      ++rows;
    }
  }
  ASSERT_GT(rows, 250u);
  SpecimenOptions o;
  o.dims = {64, 64, 64};
  o.voxels_per_diameter = 18;
  o.grains = 5;
  o.touching = 0.5;
  const SyntheticSpecimen sp = make_specimen(o);
  CtOptions co;
  co.threads = 2;
  co.fit.starts = 1;
  const CtResult r = ct_library(sp.volume, co);
  ASSERT_GE(r.library.particles.size(), 4u);
  for (const auto& p : r.library.particles) {
    const auto& d = p.descriptors.at("voxels");
    const double sph = d.at("true_sphericity"), cvx = d.at("convexity"), el = d.at("elongation"), fl = d.at("flatness");
    const double D = d.at("equivalent_diameter");
    EXPECT_NEAR(d.at("major_axis_length").get<double>() * d.at("middle_axis_length").get<double>() *
                    d.at("minor_axis_length").get<double>(), D * D * D, 1e-9 * D * D * D);
    EXPECT_GT(sph, min_sph);
    EXPECT_LE(sph, 1.0);
    EXPECT_GT(cvx, min_cvx);
    EXPECT_LE(cvx, 1.0);
    EXPECT_GT(el, min_el);
    EXPECT_GT(fl, min_fl);
    // The smoothed surface's own descriptors agree with the voxel volume (volume kept).
    EXPECT_NEAR(p.descriptors.at("scan").at("volume").get<double>() / d.at("volume").get<double>(), 1.0, 2e-3);
  }
}
