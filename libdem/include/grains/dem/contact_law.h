// Materials and the contact law (seed eq. 23 and its usual extensions). The law's axes
// (normal model, friction, damping, rolling) are chosen once per world; the per-pair
// parameters are precomputed into a small table indexed by the two materials.
#pragma once

#include <string>
#include <vector>

namespace grains::dem {

struct Material {
  std::string name = "default";
  double density = 2650;       // kg/m^3
  double kn = 1e5;             // N/m (linear) normal stiffness
  double kt = 7e4;             // N/m tangential stiffness
  double friction = 0;         // Coulomb coefficient
  double rolling_friction = 0; // dimensionless (torque cap mu_r * R * |Fn|)
  double restitution = 1;      // viscous normal damping set from this (1: none)
  double youngs = 0;           // Pa  (Hertz-Mindlin only)
  double poisson = 0.25;       //     (Hertz-Mindlin only)
  bool is_valid(std::string* why) const;
};

enum class NormalModel { Linear, Hertz };

struct ContactLawOptions {
  NormalModel normal = NormalModel::Linear;
  bool tangential_damping = false;  // apply the normal damping ratio to sliding too
  bool is_valid(std::string* why) const;
};

// Pair parameters. Stiffnesses of two different materials combine as springs in series
// scaled so that equal materials keep their own value (k = 2 k1 k2 / (k1 + k2)); friction
// is the smaller of the two (a frictionless wall stays frictionless).
struct PairParams {
  double kn = 0, kt = 0, friction = 0, rolling = 0;
  double damping_ratio = 0;      // beta, from the restitution coefficient
  double e_star = 0, g_star = 0; // Hertz-Mindlin effective moduli
};

struct MaterialTable {
  std::vector<Material> materials;
  std::vector<PairParams> pairs;  // n*n
  bool any_friction = false, any_rolling = false, any_damping = false;
  void build();
  int find(const std::string& name) const;  // -1 if absent
  const PairParams& pair(unsigned a, unsigned b) const { return pairs[a * materials.size() + b]; }
};

// beta = -ln e / sqrt(pi^2 + ln^2 e): the damping ratio giving restitution e for a linear
// spring-dashpot.
double damping_ratio_from_restitution(double e);

}  // namespace grains::dem
