// The contact law as walls use it, for wall kinds outside contacts.cpp (mesh_wall.cpp):
// the very apply_law of contacts.cpp, so facets and planes push alike.
#pragma once

#include "grains/dem/contact_law.h"
#include "grains/shape/poly_superellipsoid.h"

namespace grains::dem {

struct WallLawOut {
  Vec3 force;  // on the particle (body B), along +n for the normal part
  double fn;
  double kn;
};
// n: unit, wall -> particle. vrel: velocity of the particle's contact point minus the
// wall's. spring: tangential force (updated in place), or null without friction.
WallLawOut wall_law(const PairParams& pp, bool hertz, bool tdamp, double rstar, double mstar, double depth,
                    const Vec3& n, const Vec3& vrel, double dt, Vec3* spring);

}  // namespace grains::dem
