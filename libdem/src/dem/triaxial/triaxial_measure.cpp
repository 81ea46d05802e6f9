// Triaxial measurements (seed section 6.2): strains from the walls, stresses from the walls
// and from the contact forces, micro quantities. Formulas: docs/triaxial.md.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>

#include "dem/csv_resume.h"
#include "grains/dem/triaxial.h"
#include "grains/dem/world.h"

namespace grains::dem {

namespace {
// p and q of a symmetric stress tensor: p = tr/3, q = sqrt(3/2 s:s), s the deviator.
void invariants(const Mat3& s, double& p, double& q) {
  p = s.trace() / 3;
  const Mat3 dev = s - p * Mat3::Identity();
  q = std::sqrt(1.5 * dev.cwiseProduct(dev).sum());
}

}  // namespace

TriaxialSample measure_triaxial(const World& w, double h0, double v0, double strain_rate, double mean_diameter,
                                double density) {
  const std::array<int, 6> b = triaxial_box_walls(w);
  TriaxialSample s;
  s.time = w.time;
  s.step = w.step_count;
  const double h = w.wall(b[5]).point.z() - w.wall(b[4]).point.z();
  const double v = w.box->volume(w.walls());
  s.axial_strain = h > 0 && h0 > 0 ? std::log(h0 / h) : 0;
  s.volumetric_strain = v > 0 && v0 > 0 ? std::log(v0 / v) : 0;
  s.void_ratio = w.void_ratio();
  for (int a = 0; a < 3; ++a)
    s.wall_stress[a] = 0.5 * (triaxial_wall_stress(w, b[2 * a]) + triaxial_wall_stress(w, b[2 * a + 1]));
  invariants(Mat3(s.wall_stress.asDiagonal()), s.p_wall, s.q_wall);
  // Love-Weber over the box volume: particle pairs with their branch vectors, wall
  // contacts with the vector from the contact point to the particle's centre.
  const Mat3 c = w.contact_stress(v);
  s.contact_stress = 0.5 * (c + c.transpose());
  invariants(s.contact_stress, s.p, s.q);
  ExactSum fsum;  // over every rank's pairs (a pair: its grain i's rank)
  std::int64_t n = 0;
  for (std::size_t k = 0; k < w.pairs().size(); ++k)
    if (w.pairs().touching[k] && w.pairs().i[k] < w.owned()) {
      fsum.add(w.pairs().fn[k]);
      ++n;
    }
  n = w.total(n);
  const double fn = w.total(fsum);
  s.contacts = static_cast<int>(n);
  s.mean_normal_force = n ? fn / static_cast<double>(n) : 0;
  s.coordination_number = w.mean_coordination();
  const double pref = s.p > 0 ? s.p : s.p_wall;
  s.inertial_number = pref > 0 ? std::abs(strain_rate) * mean_diameter * std::sqrt(density / pref) : 0;
  s.kinetic_energy = w.kinetic_translational() + w.kinetic_rotational();
  return s;
}

OptionErrors TriaxialMeasure::check(const Options& o) {
  if (o.every > 0) return {};
  return {{"every", "= " + std::to_string(o.every) + " must be > 0"}};
}

void TriaxialMeasure::validate(const World& w) const { (void)triaxial_box_walls(w); }

TriaxialMeasure::~TriaxialMeasure() = default;

void TriaxialMeasure::attach(World& w) {
  const std::array<int, 6> b = triaxial_box_walls(w);
  h0_ = w.wall(b[5]).point.z() - w.wall(b[4]).point.z();
  v0_ = w.box->volume(w.walls());
  last_h_ = h0_;
  last_t_ = w.time;
  rate_ = 0;
  start_step_ = w.step_count;
  attach_step_ = w.step_count;
  rows_ = 0;
  // Grain size and density for the inertial number: mean equivalent diameter, mass / volume.
  ExactSum d, m, vol;
  for (std::size_t k = 0; k < w.owned(); ++k) {
    const ShapeEntry& e = w.shape_of(k);
    d.add(2 * e.equivalent_radius());
    m.add(w.particles().mass[k]);
    vol.add(e.volume());
  }
  const std::int64_t grains = w.total(static_cast<std::int64_t>(w.owned()));
  d_ = grains ? w.total(d) / static_cast<double>(grains) : 0;
  const double v = w.total(vol), mass = w.total(m);
  rho_ = v > 0 ? mass / v : 0;
  samples_.clear();
  started_ = false;
  out_.reset();
}

std::string TriaxialMeasure::csv_header() {
  return "time,step,axial_strain,volumetric_strain,void_ratio,sigma_xx_wall,sigma_yy_wall,sigma_zz_wall,p_wall,q_wall,"
         "q_over_p_wall,sigma_xx,sigma_yy,sigma_zz,sigma_xy,sigma_yz,sigma_xz,p,q,q_over_p,mean_normal_force,"
         "coordination_number,contacts,inertial_number,kinetic_energy";
}

std::string TriaxialMeasure::csv_row(const TriaxialSample& s) {
  std::ostringstream o;
  o << std::setprecision(10) << s.time << "," << s.step << "," << s.axial_strain << "," << s.volumetric_strain << ","
    << s.void_ratio << "," << s.wall_stress.x() << "," << s.wall_stress.y() << "," << s.wall_stress.z() << ","
    << s.p_wall << "," << s.q_wall << "," << s.q_over_p_wall() << "," << s.contact_stress(0, 0) << ","
    << s.contact_stress(1, 1) << "," << s.contact_stress(2, 2) << "," << s.contact_stress(0, 1) << ","
    << s.contact_stress(1, 2) << "," << s.contact_stress(0, 2) << "," << s.p << "," << s.q << "," << s.q_over_p() << ","
    << s.mean_normal_force << "," << s.coordination_number << "," << s.contacts << "," << s.inertial_number << ","
    << s.kinetic_energy;
  return o.str();
}

void TriaxialMeasure::record(const World& w) {
  const std::array<int, 6> b = triaxial_box_walls(w);
  const double h = w.wall(b[5]).point.z() - w.wall(b[4]).point.z();
  // The axial strain rate actually applied since the previous row (true strain).
  if (w.time > last_t_ && h > 0 && last_h_ > 0) rate_ = std::log(last_h_ / h) / (w.time - last_t_);
  last_h_ = h;
  last_t_ = w.time;
  const TriaxialSample s = measure_triaxial(w, h0_, v0_, rate_, d_, rho_);
  if (o_.keep) samples_.push_back(s);
  // One file, from rank 0 (every rank measured: the measurements are collective); the other
  // ranks count its rows alike, for their checkpoints' record.
  if (o_.file.empty()) return;
  if (w.comm() && w.comm()->rank() != 0) {
    ++rows_;
    return;
  }
  if (!out_) {
    std::filesystem::path path(o_.file);
    if (path.is_relative() && !dir_.empty()) path = std::filesystem::path(dir_) / path;
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
    const bool append = resumed_ && std::filesystem::exists(path);
    if (append) {
      // Resumed: cut the file back to the rows it held when the checkpoint was taken; the
      // interrupted run wrote rows after it that this run writes again. A checkpoint without
      // the row count (older build) cuts after the checkpoint's step instead.
      if (rows_ >= 0) {
        const std::int64_t want = rows_;
        rows_ = output::cut_csv(path, [want](std::int64_t k, const std::string&) { return k < want; });
      } else {
        const std::int64_t step = attach_step_;
        rows_ = output::cut_csv(path, [step](std::int64_t, const std::string& l) {
          const auto a = l.find(',');  // the second column is the step
          return a != std::string::npos && std::strtoll(l.c_str() + a + 1, nullptr, 10) <= step;
        });
      }
    } else {
      rows_ = 0;
    }
    out_ = std::make_unique<std::ofstream>(path, append ? std::ios::app : std::ios::trunc);
    if (!*out_) throw std::runtime_error(path.string() + ": cannot write");
    if (!append) *out_ << csv_header() << "\n";
  }
  // Flushed per row: a killed run keeps every row written so far (rows are whole lines).
  *out_ << csv_row(s) << "\n";
  out_->flush();
  ++rows_;
}

void TriaxialMeasure::after_step(World& w) {
  if (!started_) {
    started_ = true;
    if (!resumed_) {
      // The reference row (eps = 0) describes the state the stage started from; the first
      // step has already moved the walls by one step, negligible but recorded as such.
      record(w);
      return;
    }
  }
  if ((w.step_count - start_step_) % o_.every == 0) record(w);
}

void TriaxialMeasure::save(std::ostream& os) const {
  for (double x : {h0_, v0_, d_, rho_, last_h_, last_t_, rate_})
    os.write(reinterpret_cast<const char*>(&x), sizeof x);
  os.write(reinterpret_cast<const char*>(&start_step_), sizeof start_step_);
  // Rows in the file now: a resumed run cuts the file back to them.
  const std::int64_t rows = o_.file.empty() ? 0 : rows_;
  os.write(reinterpret_cast<const char*>(&rows), sizeof rows);
}

void TriaxialMeasure::load(std::istream& is) {
  for (double* x : {&h0_, &v0_, &d_, &rho_, &last_h_, &last_t_, &rate_})
    is.read(reinterpret_cast<char*>(x), sizeof *x);
  is.read(reinterpret_cast<char*>(&start_step_), sizeof start_step_);
  // Checkpoints of builds before the row count: -1, cut by step instead.
  if (!is.read(reinterpret_cast<char*>(&rows_), sizeof rows_)) rows_ = -1;
  resumed_ = true;
  started_ = false;
}

namespace {
const RegisterEffect kRegister("triaxial_measure", [](OptionReader& r) {
  TriaxialMeasure::Options o;
  o.every = r.integer("every", o.every);
  o.file = r.string("file", o.file);
  return make_checked<TriaxialMeasure>(r, o);
});
}  // namespace

}  // namespace grains::dem
