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
  EXPECT_EQ(e.bound.length_scale, contact::cheap_bounding_radius(s, e.unit.mass_centre));
  e.set_scale(0.5);
  EXPECT_DOUBLE_EQ(e.bounding_radius(), 0.5 * ref.radius);
  EXPECT_EQ(e.bound.box_centre, ref.box_centre * 0.5);
  // The solvers' length scale is the scaled shape's own, not the scaled number (they may
  // differ in the last bit): the detector's tolerances as for a shape made at this size.
  EXPECT_EQ(e.bound.length_scale, contact::cheap_bounding_radius(e.shape, e.mass_centre()));
  e.set_scale(1.1);  // (0.5 scales exactly; 1.1 does not, for this shape)
  EXPECT_EQ(e.bound.length_scale, contact::cheap_bounding_radius(e.shape, e.mass_centre()));
  EXPECT_NE(e.bound.length_scale, e.base_bound.scaled(1.1).length_scale);
  // Spheres keep their radius exactly: the analytic sphere path uses it as the radius.
  const dem::ShapeEntry sp(PolySuperellipsoid::sphere(0.3));
  EXPECT_EQ(sp.bounding_radius(), 0.3);
}
