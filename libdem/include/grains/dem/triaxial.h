// Triaxial compression (seed section 6.2) as two effects on the world's box:
//
//   triaxial          BeforeStep. Drives the six box walls. Lateral walls (x-, x+, y-, y+)
//                     are stress-controlled servos at the confining stress; the axial walls
//                     (z-, z+) either follow the same servo (mode "isotropic": consolidation)
//                     or close at a constant TRUE axial strain rate (modes "drained" and
//                     "undrained"; in "undrained" the lateral walls instead open so that the
//                     box volume stays constant).
//   triaxial_measure  AfterStep. Every N steps a row of triaxial.csv (in the run folder):
//                     strains, stresses from the walls and from the contact forces
//                     (Love-Weber, seed eq. 39), mean normal contact force, coordination,
//                     void ratio, inertial number. Rows are also kept in memory (tests).
//
// The servo (per lateral wall, along its inward normal), each step:
//   v = gain * (sigma_target - sigma) * A / (k_sum * dt),  |v| <= max_velocity,
// sigma = -F.n / A the wall's measured stress, A its current area, k_sum the sum of the
// normal stiffnesses of the wall's REAL (touching) contacts only, as World::plane_phase
// measures them. Counting every bounding-box candidate (as the reference code does) makes
// k_sum too large, so the wall under-reacts and the confining stress lags. With gain <= 1
// the wall never asks for more than the force error it sees in one step.
//
// Formulas of every measured quantity: docs/triaxial.md.
#pragma once

#include <array>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "grains/dem/effect.h"
#include "grains/shape/poly_superellipsoid.h"

namespace grains::dem {

class World;

// Box-wall indices (into World::walls) in the order x-, x+, y-, y+, z-, z+.
std::array<int, 6> triaxial_box_walls(const World& w);
// Normal stress on wall index k (compressive > 0), over its current box area.
double triaxial_wall_stress(const World& w, int k);

class TriaxialLoading final : public Effect {
 public:
  enum class Mode { Isotropic, Drained, Undrained };
  struct Options {
    Mode mode = Mode::Drained;
    double confining = 1e5;         // Pa, compressive > 0
    double strain_rate = 0.01;      // 1/s, true axial strain rate (compression > 0), sheared modes
    double target_strain = 0;       // converged() once eps_a = ln(H0/H) reaches it (0: never)
    double gain = 0.5;              // (0, 1]
    double max_velocity = 0;        // m/s; 0: 1e-3 mean bounding radius per step
    double tolerance = 0.01;        // isotropic: converged when every wall is within this
  };
  static OptionErrors check(const Options& o);
  explicit TriaxialLoading(Options o) : o_(o) {}
  const char* name() const override { return "triaxial"; }
  unsigned phases() const override { return Phase::BeforeStep; }
  void attach(World& w) override;
  void validate(const World& w) const override;
  void before_step(World& w) override;
  bool converged(const World& w) const override;
  std::string status(const World& w) const override;
  void save(std::ostream& os) const override;
  void load(std::istream& is) override;
  const Options& options() const { return o_; }
  // Height, volume at the start of the stage.
  double h0() const { return h0_; }
  double v0() const { return v0_; }
  double axial_strain(const World& w) const;
  double max_velocity() const { return vmax_; }

 private:
  double servo_velocity(const World& w, int k, double target) const;
  Options o_;
  std::array<int, 6> idx_{};
  double h0_ = 0, v0_ = 0, vmax_ = 0;
};

// One row of the measurement (also a row of triaxial.csv).
struct TriaxialSample {
  double time = 0;
  std::int64_t step = 0;
  double axial_strain = 0;       // ln(H0/H)
  double volumetric_strain = 0;  // ln(V0/V); negative = dilation
  double void_ratio = 0;
  Vec3 wall_stress = Vec3::Zero();  // mean of the two opposite walls, per axis
  double p_wall = 0, q_wall = 0;
  Mat3 contact_stress = Mat3::Zero();  // Love-Weber, symmetrised
  double p = 0, q = 0;                 // from contact_stress
  double mean_normal_force = 0;        // over touching particle-particle contacts
  double coordination_number = 0;      // 2 C / N, particle-particle contacts
  double inertial_number = 0;          // strain rate * d * sqrt(rho / p)
  double kinetic_energy = 0;
  int contacts = 0;
  double q_over_p() const { return p > 0 ? q / p : 0; }
  double q_over_p_wall() const { return p_wall > 0 ? q_wall / p_wall : 0; }
};

// Measures the box specimen at a world state. h0, v0: reference height and volume;
// strain_rate: for the inertial number (1/s); mean_diameter, density: of the grains.
TriaxialSample measure_triaxial(const World& w, double h0, double v0, double strain_rate, double mean_diameter,
                                double density);

class TriaxialMeasure final : public Effect {
 public:
  struct Options {
    std::int64_t every = 100;        // steps between rows (> 0)
    std::string file = "triaxial.csv";  // in the run folder (set_output_dir); "" : memory only
    bool keep = true;                // keep the rows in memory (samples())
  };
  static OptionErrors check(const Options& o);
  explicit TriaxialMeasure(Options o) : o_(std::move(o)) {}
  ~TriaxialMeasure() override;
  const char* name() const override { return "triaxial_measure"; }
  unsigned phases() const override { return Phase::AfterStep; }
  void attach(World& w) override;
  void validate(const World& w) const override;
  void after_step(World& w) override;
  void save(std::ostream& os) const override;
  void load(std::istream& is) override;
  // The folder triaxial.csv goes to (the run folder); called before the run starts.
  void set_output_dir(const std::string& dir) override { dir_ = dir; }
  const std::vector<TriaxialSample>& samples() const { return samples_; }
  static std::string csv_header();
  static std::string csv_row(const TriaxialSample& s);

 private:
  void record(const World& w);
  Options o_;
  std::string dir_;
  double h0_ = 0, v0_ = 0, d_ = 0, rho_ = 0;
  double last_h_ = 0, last_t_ = 0, rate_ = 0;
  std::int64_t start_step_ = 0;
  // Step at attach (a resumed run: the checkpoint's step) and data rows in the file, saved in
  // checkpoints so that a resumed run cuts the rows written after its checkpoint.
  std::int64_t attach_step_ = 0, rows_ = 0;
  bool started_ = false, resumed_ = false;
  std::vector<TriaxialSample> samples_;
  std::unique_ptr<std::ofstream> out_;
};

}  // namespace grains::dem
