// The shape table caches the contact prefilter's exact bound once per shape (one
// implementation: grains/shape/bounds.h via contact::bound) and scales it with the shape.
#include <gtest/gtest.h>

#include "grains/contact/contact.h"
#include "grains/dem/particles.h"
#include "grains/shape/bounds.h"

using namespace grains;

TEST(DemShapeBounds, CachedBoundIsTheExactOneAndScales) {
  const PolySuperellipsoid s({1.2, 0.5, 0.9, 0.4, 0.7, 1.1}, 0.6, 1.4);
  dem::ShapeEntry e(s);
  const contact::Bound ref = contact::bound(s, e.unit.mass_centre);
  EXPECT_EQ(e.bound.radius, ref.radius);
  EXPECT_EQ(e.bounding_radius(), bounding_radius(s, e.unit.mass_centre));
  EXPECT_EQ(e.bound.box_half, ref.box_half);
  e.set_scale(0.5);
  EXPECT_DOUBLE_EQ(e.bounding_radius(), 0.5 * ref.radius);
  EXPECT_EQ(e.bound.box_centre, ref.box_centre * 0.5);
  // Spheres keep their radius exactly: the analytic sphere path uses it as the radius.
  const dem::ShapeEntry sp(PolySuperellipsoid::sphere(0.3));
  EXPECT_EQ(sp.bounding_radius(), 0.3);
}
