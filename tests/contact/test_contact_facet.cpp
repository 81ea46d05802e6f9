// Particle-triangle contacts against an independent oracle: the depth is the minimum over
// unit c of h(c) = c.S_A(c) + max_i(-c.v_i) (particle minus triangle), found by a dense
// search of the sphere and a pattern search.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "grains/contact/contact.h"
#include "grains/contact/support_map.h"
#include "grains/contact/validation.h"
#include "grains/shape/mass_properties.h"

using namespace grains;
using namespace grains::contact;

namespace {

double h_T(const PosedShape& a, const Vec3* v, const Vec3& c) {
  const Vec3 pa = a.support(c);
  double m = -INFINITY;
  for (int i = 0; i < 3; ++i) m = std::max(m, -c.dot(v[i]));
  return c.dot(pa) + m;
}

double oracle(const PosedShape& a, const Vec3* v) {
  // h is not smooth here (the triangle's support jumps between vertices), so the refinement
  // is a stochastic pattern search from the best few samples: random directions follow the
  // narrow valleys along the kinks that a fixed stencil stalls in.
  const int n = 20000;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  std::vector<std::pair<double, Vec3>> samples;
  for (int i = 0; i < n; ++i) {
    const double z = 1 - (2.0 * i + 1) / n, r = std::sqrt(1 - z * z), t = golden * i;
    const Vec3 c(r * std::cos(t), r * std::sin(t), z);
    samples.emplace_back(h_T(a, v, c), c);
  }
  std::partial_sort(samples.begin(), samples.begin() + 5, samples.end(),
                    [](const auto& x, const auto& y) { return x.first < y.first; });
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(0, 2 * M_PI);
  double overall = INFINITY;
  for (int s = 0; s < 5; ++s) {
    double best = samples[s].first;
    Vec3 bc = samples[s].second;
    double step = 0.05;
    int fails = 0;
    while (step > 1e-11) {
      Vec3 t1, t2;
      tangent_basis(bc, &t1, &t2);
      const double ang = U(rng);
      const Vec3 c = (bc + step * (std::cos(ang) * t1 + std::sin(ang) * t2)).normalized();
      const double h = h_T(a, v, c);
      if (h < best) {
        best = h, bc = c, fails = 0;
        step *= 1.5;
      } else if (++fails > 24) {
        step *= 0.5, fails = 0;
      }
    }
    overall = std::min(overall, best);
  }
  return overall;
}

}  // namespace

TEST(ContactFacet, RandomFaceEdgeVertexContactsMatchOracle) {
  std::mt19937_64 rng(91);
  std::uniform_real_distribution<double> U(0, 1);
  const validation::ShapeRanges r = validation::ShapeRanges::of(validation::Group::PolySuperellipsoid);
  int features[4] = {0, 0, 0, 0};
  for (int i = 0; i < 60; ++i) {
    const PolySuperellipsoid s = validation::random_shape(r, rng);
    const Vec3 xc = mass_properties(s).mass_centre;
    Vec3 v[3] = {Vec3(-1.5, -1.2, 0.1), Vec3(1.7, -1.0, -0.1), Vec3(0.1, 1.6, 0.05)};
    // The touching point on the triangle: inside, on an edge or at a vertex.
    Vec3 q;
    const int kind = i % 3;
    if (kind == 0) {
      double b1 = U(rng), b2 = U(rng);
      if (b1 + b2 > 1) b1 = 1 - b1, b2 = 1 - b2;
      q = v[0] + b1 * (v[1] - v[0]) + b2 * (v[2] - v[0]);
    } else if (kind == 1) {
      const int e = i % 3;
      q = v[e] + U(rng) * (v[(e + 1) % 3] - v[e]);
    } else {
      q = v[i % 3];
    }
    // The particle above the face, its normal (A->B) down and tilted up to ~35 degrees: a
    // steeper tilt makes a particle that leans half through the triangle, not a DEM contact.
    const Vec3 nf = (v[1] - v[0]).cross(v[2] - v[0]).normalized();
    Vec3 c = validation::random_unit(rng);
    c = (-nf + 0.7 * (c - c.dot(nf) * nf)).normalized();
    const Quat qa = validation::random_rotation(rng);
    const double d = 1e-3 + 5e-3 * U(rng);
    PosedShape a(s, xc, Vec3::Zero(), qa);
    a.position = q + d * c - (a.support(c) - a.position);  // S_A(c) = q + d c: overlap <= d
    const double D = oracle(a, v);
    const Result res = collide_triangle(a, v[0], v[1], v[2]);
    ASSERT_TRUE(std::isfinite(res.depth) && res.normal.allFinite() && res.point_b.allFinite()) << i;
    if (D > 1e-12) {
      EXPECT_TRUE(res.touching) << i << " oracle " << D;
    }
    if (D < -1e-12) {
      EXPECT_FALSE(res.touching) << i << " oracle " << D;
    }
    if (res.touching) {
      EXPECT_LE(res.depth, D + 1e-8) << i << " " << to_string(res.feature);
      EXPECT_GE(res.depth, D - 1e-2 * std::abs(D)) << i << " shallower than the oracle: check it";
      EXPECT_NEAR(h_T(a, v, res.normal), res.depth, 1e-9) << i;
      ++features[int(res.feature)];
    }
  }
  EXPECT_GT(features[int(Feature::Face)], 0);
  EXPECT_GT(features[int(Feature::Edge)], 0);
  EXPECT_GT(features[int(Feature::Vertex)], 0);
}

TEST(ContactFacet, DegenerateTrianglesAndCentreInPlaneStayFinite) {
  const PolySuperellipsoid s({0.5, 0.4, 0.5, 0.6, 0.5, 0.3}, 0.7, 1.3);
  const PosedShape a(s, mass_properties(s).mass_centre, Vec3(0.1, 0.2, 0.3), Quat(0.9, 0.1, 0.3, -0.2));
  const Vec3 p(0.1, 0.2, 0.0), q(1.0, 0.2, 0.0), r(-1.0, 0.2, 0.0);
  for (const auto& tri : {std::array<Vec3, 3>{p, q, r}, std::array<Vec3, 3>{p, p, q}, std::array<Vec3, 3>{p, p, p},
                          std::array<Vec3, 3>{Vec3(0.1, 0.2, 0.3), Vec3(2, 0.2, 0.3), Vec3(0.1, 2, 0.3)}}) {
    const Result res = collide_triangle(a, tri[0], tri[1], tri[2]);
    EXPECT_TRUE(std::isfinite(res.depth) && res.normal.allFinite() && res.point_a.allFinite() && res.point_b.allFinite());
    EXPECT_TRUE(res.touching);  // every one of them passes through the particle
    EXPECT_NEAR(res.normal.norm(), 1, 1e-9);
  }
}
