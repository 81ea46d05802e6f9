#include "grains/library/library.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "grains/shape/output_file.h"
#include "grains/shape/validate.h"

namespace grains::library {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw LibraryError(where + ": " + what);
}

std::string type_name(const json& j) { return j.type_name(); }

const json& need(const json& obj, const char* key, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end()) fail(where, std::string("missing key \"") + key + "\"");
  return *it;
}

double number(const json& j, const std::string& where) {
  if (!j.is_number()) fail(where, "expected a number, found " + type_name(j) + " " + j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(where, "value is not finite");
  return v;
}

template <int N>
std::array<double, N> numbers(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != N)
    fail(where, "expected an array of " + std::to_string(N) + " numbers, found " + j.dump());
  std::array<double, N> out{};
  for (int i = 0; i < N; ++i) out[i] = number(j[i], where + "[" + std::to_string(i) + "]");
  return out;
}

Vec3 vec3(const json& j, const std::string& where) {
  const auto a = numbers<3>(j, where);
  return {a[0], a[1], a[2]};
}

json vec_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

json mat_json(const Mat3& m) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) rows.push_back(json::array({m(i, 0), m(i, 1), m(i, 2)}));
  return rows;
}

Mat3 mat3(const json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) fail(where, "expected a 3x3 array of numbers, found " + j.dump());
  Mat3 m;
  for (int i = 0; i < 3; ++i) {
    const auto row = numbers<3>(j[i], where + "[" + std::to_string(i) + "]");
    for (int k = 0; k < 3; ++k) m(i, k) = row[k];
  }
  return m;
}

std::string string_of(const json& j, const std::string& where) {
  if (!j.is_string()) fail(where, "expected a string, found " + type_name(j) + " " + j.dump());
  return j.get<std::string>();
}

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

std::optional<double> optional_number_from(const json& obj, const char* key, const std::string& where) {
  auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) return std::nullopt;
  return number(*it, where + "." + key);
}

// The shared atomic writer; its OutputError becomes a LibraryError (the documented type).
void write_atomically(const std::string& path, const std::string& text) {
  try {
    write_file_atomically(path, text);
  } catch (const OutputError& e) {
    throw LibraryError(e.what());
  }
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string csv_number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

// Scalar leaves of a descriptor object, keyed "a.b" for nested objects (arrays are kept
// whole as JSON text): the descriptor set is open, so the table takes what it finds.
void flatten(const json& j, const std::string& prefix, std::vector<std::pair<std::string, json>>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
  } else {
    out.emplace_back(prefix, j);
  }
}

std::string csv_value(const json& v) {
  if (v.is_null()) return "";
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number()) return csv_number(v.get<double>());
  if (v.is_string()) return csv_field(v.get<std::string>());
  return csv_field(v.dump());
}

}  // namespace

Properties properties_of(const PolySuperellipsoid& shape) {
  const MassProperties m = mass_properties(shape, 1.0);
  return {m.volume, m.mass_centre, m.inertia};
}

double equivalent_diameter(double volume) { return std::cbrt(6.0 * volume / M_PI); }

const Particle* Library::find(const std::string& id) const {
  for (const auto& p : particles)
    if (p.id == id) return &p;
  return nullptr;
}

Particle particle_from_fit(std::string id, std::string source, const fit::FitResult& f) {
  Particle p;
  p.id = std::move(id);
  p.source = std::move(source);
  p.shape = f.shape;
  p.pose.centre = f.centre;
  p.pose.orientation = f.orientation.normalized();
  p.properties = properties_of(f.shape);
  p.fit = f.report;
  return p;
}

json to_json(const fit::FitReport& r) {
  json j;
  j["solver"] = r.solver;
  j["objective"] = r.objective;
  j["loss"] = r.loss;
  j["status"] = r.status;
  j["converged"] = r.converged;
  j["iterations"] = r.iterations;
  j["starts"] = r.starts;
  j["time_s"] = r.time_s;
  j["solve_time_s"] = r.solve_time_s;
  j["final_cost"] = r.final_cost;
  j["n_points"] = r.n_points;
  j["solve_points"] = r.solve_points;
  j["rms_distance"] = r.rms_distance;
  j["max_distance"] = r.max_distance;
  j["max_distance_index"] = r.max_distance_index;
  j["rms_relative"] = r.rms_relative;
  j["max_relative"] = r.max_relative;
  j["equivalent_radius"] = r.equivalent_radius;
  j["scan_volume"] = r.scan_volume;
  j["scan_volume_source"] = r.scan_volume_source;
  j["scan_equivalent_radius"] = r.scan_equivalent_radius;
  j["distance_accuracy"] = r.distance_accuracy;
  j["fitted_volume"] = r.fitted_volume;
  j["mesh_volume"] = optional_number(r.mesh_volume);
  j["hull_volume"] = optional_number(r.hull_volume);
  j["euler_zyx_deg"] = r.euler_zyx_deg;
  j["orientation_ill_posed"] = r.orientation_ill_posed;
  j["radial_rms_distance"] = optional_number(r.radial_rms_distance);
  j["distance_stage_kept"] = r.distance_stage_kept;
  if (!r.std_errors.empty()) {
    json se = json::object();
    for (std::size_t i = 0; i < r.std_errors.size() && i < 14; ++i) se[fit::parameter_names()[i]] = r.std_errors[i];
    j["std_errors"] = se;
  }
  j["undetermined"] = r.undetermined;
  j["implausible"] = r.implausible;
  j["notes"] = r.notes;
  return j;
}

fit::FitReport fit_report_from_json(const json& j, const std::string& where) {
  if (!j.is_object()) fail(where, "expected an object, found " + type_name(j));
  fit::FitReport r;
  // rms_distance and max_distance are the report's point; the rest is informative and may
  // be absent (hand-made or older files).
  r.rms_distance = number(need(j, "rms_distance", where), where + ".rms_distance");
  r.max_distance = number(need(j, "max_distance", where), where + ".max_distance");
  if (r.rms_distance < 0 || r.max_distance < r.rms_distance)
    fail(where, "need 0 <= rms_distance <= max_distance, found " + std::to_string(r.rms_distance) + ", " +
                    std::to_string(r.max_distance));
  auto str = [&](const char* k, std::string& dst) {
    if (auto it = j.find(k); it != j.end()) dst = string_of(*it, where + "." + k);
  };
  auto num = [&](const char* k, double& dst) {
    if (auto it = j.find(k); it != j.end() && !it->is_null()) dst = number(*it, where + "." + k);
  };
  auto boolean = [&](const char* k, bool& dst) {
    if (auto it = j.find(k); it != j.end()) {
      if (!it->is_boolean()) fail(where + "." + k, "expected true or false, found " + it->dump());
      dst = it->get<bool>();
    }
  };
  str("solver", r.solver);
  str("objective", r.objective);
  str("loss", r.loss);
  str("status", r.status);
  str("scan_volume_source", r.scan_volume_source);
  str("implausible", r.implausible);
  boolean("converged", r.converged);
  boolean("orientation_ill_posed", r.orientation_ill_posed);
  // Counts: whole numbers in range before the cast (1e300 cast to int is undefined).
  auto whole = [&](const char* k, double hi) -> std::uint64_t {
    double v = 0;
    num(k, v);
    try {
      return validate::count(v, 0, static_cast<std::uint64_t>(hi), where + "." + k);
    } catch (const InputError& e) {
      throw LibraryError(e.what());
    }
  };
  r.iterations = static_cast<int>(whole("iterations", 2147483647.0));
  r.starts = static_cast<int>(whole("starts", 2147483647.0));
  r.n_points = static_cast<std::size_t>(whole("n_points", 9007199254740992.0));
  r.solve_points = static_cast<std::size_t>(whole("solve_points", 9007199254740992.0));
  boolean("distance_stage_kept", r.distance_stage_kept);
  r.radial_rms_distance = optional_number_from(j, "radial_rms_distance", where);
  r.max_distance_index = static_cast<std::size_t>(whole("max_distance_index", 9007199254740992.0));
  num("time_s", r.time_s);
  num("solve_time_s", r.solve_time_s);
  num("final_cost", r.final_cost);
  num("rms_relative", r.rms_relative);
  num("max_relative", r.max_relative);
  num("equivalent_radius", r.equivalent_radius);
  num("scan_volume", r.scan_volume);
  num("scan_equivalent_radius", r.scan_equivalent_radius);
  num("distance_accuracy", r.distance_accuracy);
  num("fitted_volume", r.fitted_volume);
  r.mesh_volume = optional_number_from(j, "mesh_volume", where);
  r.hull_volume = optional_number_from(j, "hull_volume", where);
  if (auto e = j.find("euler_zyx_deg"); e != j.end()) r.euler_zyx_deg = numbers<3>(*e, where + ".euler_zyx_deg");
  if (auto se = j.find("std_errors"); se != j.end() && !se->is_null()) {
    if (!se->is_object()) fail(where + ".std_errors", "expected an object of parameter -> number");
    r.std_errors.assign(14, 0.0);
    for (int i = 0; i < 14; ++i) {
      const char* k = fit::parameter_names()[i];
      r.std_errors[i] = number(need(*se, k, where + ".std_errors"), where + ".std_errors." + k);
    }
  }
  if (auto u = j.find("undetermined"); u != j.end()) {
    if (!u->is_array()) fail(where + ".undetermined", "expected an array of strings");
    for (std::size_t i = 0; i < u->size(); ++i)
      r.undetermined.push_back(string_of((*u)[i], where + ".undetermined[" + std::to_string(i) + "]"));
  }
  if (auto n = j.find("notes"); n != j.end()) {
    if (!n->is_array()) fail(where + ".notes", "expected an array of strings");
    for (std::size_t i = 0; i < n->size(); ++i)
      r.notes.push_back(string_of((*n)[i], where + ".notes[" + std::to_string(i) + "]"));
  }
  return r;
}

json to_json(const Particle& p) {
  json j;
  j["id"] = p.id;
  j["source"] = p.source;
  if (p.label) j["label"] = *p.label;
  const auto& r = p.shape.radii();
  j["shape"] = {{"r", r}, {"eps", {p.shape.e1(), p.shape.e2()}}};
  const auto q = p.pose.orientation.normalized();
  j["pose"] = {{"centre", vec_json(p.pose.centre)}, {"quaternion", {q.w(), q.x(), q.y(), q.z()}}};
  j["properties"] = {{"volume", p.properties.volume},
                     {"mass_centre", vec_json(p.properties.mass_centre)},
                     {"inertia", mat_json(p.properties.inertia)}};
  j["descriptors"] = p.descriptors.is_null() ? json::object() : p.descriptors;
  if (p.fit) j["fit"] = to_json(*p.fit);
  return j;
}

json to_json(const Library& lib) {
  json j;
  j["format"] = kFormat;
  j["version"] = kVersion;
  j["info"] = lib.info.is_null() ? json::object() : lib.info;
  json ps = json::array();
  for (const auto& p : lib.particles) ps.push_back(to_json(p));
  j["particles"] = std::move(ps);
  return j;
}

Library library_from_json(const json& j, const std::string& name) {
  if (!j.is_object()) fail(name, "top level must be a JSON object, found " + type_name(j));
  const json& format = need(j, "format", name);
  if (!format.is_string() || format.get<std::string>() != kFormat)
    fail(name + ": key format", std::string("expected \"") + kFormat + "\", found " + format.dump());
  const json& version = need(j, "version", name);
  if (!version.is_number_integer() || version.get<int>() != kVersion)
    fail(name + ": key version", "unsupported version " + version.dump() + " (this build reads version " +
                                     std::to_string(kVersion) + ")");
  Library lib;
  if (auto it = j.find("info"); it != j.end()) {
    if (!it->is_object()) fail(name + ": key info", "expected an object, found " + type_name(*it));
    lib.info = *it;
  }
  const json& ps = need(j, "particles", name);
  if (!ps.is_array()) fail(name + ": key particles", "expected an array, found " + type_name(ps));
  std::set<std::string> ids;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const json& pj = ps[i];
    std::string where = name + ": particles[" + std::to_string(i) + "]";
    if (!pj.is_object()) fail(where, "expected an object, found " + type_name(pj));
    Particle p;
    p.id = string_of(need(pj, "id", where), where + ": key id");
    if (p.id.empty()) fail(where + ": key id", "must not be empty");
    where += " (id \"" + p.id + "\")";
    if (!ids.insert(p.id).second) fail(where + ": key id", "duplicate id \"" + p.id + "\"");
    if (auto it = pj.find("source"); it != pj.end()) p.source = string_of(*it, where + ": key source");
    if (auto it = pj.find("label"); it != pj.end() && !it->is_null()) {
      if (!it->is_number_integer() || it->get<std::int64_t>() < 0 || it->get<std::int64_t>() > 0xffffffffll)
        fail(where + ": key label", "expected an integer in [0, 2^32), found " + it->dump());
      p.label = it->get<std::int64_t>();
    }

    const json& sj = need(pj, "shape", where);
    if (!sj.is_object()) fail(where + ": key shape", "expected an object, found " + type_name(sj));
    const auto r = numbers<6>(need(sj, "r", where + ": key shape"), where + ": key shape.r");
    const auto eps = numbers<2>(need(sj, "eps", where + ": key shape"), where + ": key shape.eps");
    try {
      validate::shape_params(r, eps[0], eps[1], where + ": key shape");
      p.shape = PolySuperellipsoid(r, eps[0], eps[1]);
    } catch (const std::invalid_argument& e) {  // InputError (range) or ShapeError
      throw LibraryError(e.what());
    }

    if (auto it = pj.find("pose"); it != pj.end()) {
      const std::string w = where + ": key pose";
      if (!it->is_object()) fail(w, "expected an object, found " + type_name(*it));
      p.pose.centre = vec3(need(*it, "centre", w), w + ".centre");
      for (int k = 0; k < 3; ++k) {
        try {
          validate::coordinate(p.pose.centre[k], w + ".centre[" + std::to_string(k) + "]");
        } catch (const InputError& e) {
          throw LibraryError(e.what());
        }
      }
      const auto q = numbers<4>(need(*it, "quaternion", w), w + ".quaternion");
      const Eigen::Quaterniond quat(q[0], q[1], q[2], q[3]);
      // Written with 17 digits, a unit quaternion reads back unit to ~1e-16; anything far
      // from unit is a hand edit or a different convention, not rounding.
      if (std::abs(quat.norm() - 1.0) > 1e-6)
        fail(w + ".quaternion", "not a unit quaternion [w, x, y, z] (norm " + std::to_string(quat.norm()) + ")");
      p.pose.orientation = quat.normalized();
    }

    if (auto it = pj.find("properties"); it != pj.end()) {
      const std::string w = where + ": key properties";
      if (!it->is_object()) fail(w, "expected an object, found " + type_name(*it));
      p.properties.volume = number(need(*it, "volume", w), w + ".volume");
      if (!(p.properties.volume > 0)) fail(w + ".volume", "must be > 0");
      p.properties.mass_centre = vec3(need(*it, "mass_centre", w), w + ".mass_centre");
      p.properties.inertia = mat3(need(*it, "inertia", w), w + ".inertia");
      const Mat3& I = p.properties.inertia;
      if ((I - I.transpose()).cwiseAbs().maxCoeff() > 1e-9 * I.cwiseAbs().maxCoeff())
        fail(w + ".inertia", "not symmetric");
      // Derived data kept for readers of the file: it must be the shape's, or every mass
      // and inertia downstream is a plausible-looking wrong number. 1e-4 relative admits
      // values rounded by hand, not values of another shape.
      const Properties want = properties_of(p.shape);
      if (std::abs(p.properties.volume - want.volume) > 1e-4 * want.volume)
        fail(w + ".volume", validate::format_value(p.properties.volume) + " is not the shape's volume " +
                                validate::format_value(want.volume) + " (leave properties out to have them computed)");
      const double scale = want.inertia.cwiseAbs().maxCoeff();
      if ((I - want.inertia).cwiseAbs().maxCoeff() > 1e-4 * scale)
        fail(w + ".inertia", "is not the shape's inertia (largest component " + validate::format_value(scale) +
                                 "; leave properties out to have them computed)");
      const double size = p.shape.max_radius();
      if ((p.properties.mass_centre - want.mass_centre).cwiseAbs().maxCoeff() > 1e-4 * size)
        fail(w + ".mass_centre", "is not the shape's mass centre (leave properties out to have them computed)");
    } else {
      p.properties = properties_of(p.shape);  // derived data: recompute when left out
    }

    if (auto it = pj.find("descriptors"); it != pj.end() && !it->is_null()) {
      if (!it->is_object()) fail(where + ": key descriptors", "expected an object, found " + type_name(*it));
      p.descriptors = *it;
    }
    if (auto it = pj.find("fit"); it != pj.end() && !it->is_null())
      p.fit = fit_report_from_json(*it, where + ": key fit");
    lib.particles.push_back(std::move(p));
  }
  return lib;
}

Library read_library(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw LibraryError(path + ": cannot open: " + std::strerror(errno));
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw LibraryError(path + ": file is empty");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::out_of_range& e) {
    // A number beyond double (1e400): nlohmann reports it as out_of_range, not parse_error.
    throw LibraryError(path + ": not valid JSON: " + e.what());
  } catch (const json::parse_error& e) {
    // e.byte is the offset of the error: turn it into a line number people can use.
    const std::size_t upto = std::min<std::size_t>(e.byte, text.size());
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(upto), '\n');
    throw LibraryError(path + ":" + std::to_string(line) + ": not valid JSON: " + e.what());
  }
  return library_from_json(j, path);
}

void write_library(const Library& lib, const std::string& path) {
  write_atomically(path, to_json(lib).dump(1) + "\n");
}

std::vector<std::string> csv_header() {
  return {"id",           "source",       "rx+",          "rx-",          "ry+",          "ry-",
          "rz+",          "rz-",          "e1",           "e2",           "centre_x",     "centre_y",
          "centre_z",     "q_w",          "q_x",          "q_y",          "q_z",          "volume",
          "equivalent_diameter", "mass_centre_x", "mass_centre_y", "mass_centre_z", "I_xx", "I_yy",
          "I_zz",         "I_xy",         "I_xz",         "I_yz",         "rms_distance", "max_distance",
          "rms_relative", "max_relative", "fitted_volume", "mesh_volume", "hull_volume", "solver",
          "objective",    "status",       "iterations",   "time_s",       "orientation_ill_posed"};
}

std::string to_csv(const Library& lib) {
  // Descriptor columns: the union of the scalar keys found, in order of first appearance.
  std::vector<std::string> dkeys;
  std::set<std::string> seen;
  for (const auto& p : lib.particles) {
    std::vector<std::pair<std::string, json>> flat;
    flatten(p.descriptors, "", flat);
    for (const auto& [k, v] : flat)
      if (!k.empty() && seen.insert(k).second) dkeys.push_back(k);
  }
  std::ostringstream out;
  auto header = csv_header();
  for (std::size_t i = 0; i < header.size(); ++i) out << (i ? "," : "") << header[i];
  for (const auto& k : dkeys) out << "," << csv_field("descriptor." + k);
  out << "\n";
  for (const auto& p : lib.particles) {
    std::vector<std::string> row;
    row.push_back(csv_field(p.id));
    row.push_back(csv_field(p.source));
    for (double v : p.shape.params()) row.push_back(csv_number(v));
    for (int i = 0; i < 3; ++i) row.push_back(csv_number(p.pose.centre[i]));
    const auto q = p.pose.orientation;
    for (double v : {q.w(), q.x(), q.y(), q.z()}) row.push_back(csv_number(v));
    row.push_back(csv_number(p.properties.volume));
    row.push_back(csv_number(equivalent_diameter(p.properties.volume)));
    for (int i = 0; i < 3; ++i) row.push_back(csv_number(p.properties.mass_centre[i]));
    const Mat3& I = p.properties.inertia;
    for (double v : {I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2)}) row.push_back(csv_number(v));
    if (p.fit) {
      const auto& f = *p.fit;
      for (double v : {f.rms_distance, f.max_distance, f.rms_relative, f.max_relative, f.fitted_volume})
        row.push_back(csv_number(v));
      row.push_back(f.mesh_volume ? csv_number(*f.mesh_volume) : "");
      row.push_back(f.hull_volume ? csv_number(*f.hull_volume) : "");
      row.push_back(csv_field(f.solver));
      row.push_back(csv_field(f.objective));
      row.push_back(csv_field(f.status));
      row.push_back(std::to_string(f.iterations));
      row.push_back(csv_number(f.time_s));
      row.push_back(f.orientation_ill_posed ? "1" : "0");
    } else {
      for (int i = 0; i < 13; ++i) row.emplace_back();
    }
    std::vector<std::pair<std::string, json>> flat;
    flatten(p.descriptors, "", flat);
    for (const auto& k : dkeys) {
      std::string v;
      for (const auto& [fk, fv] : flat)
        if (fk == k) v = csv_value(fv);
      row.push_back(v);
    }
    for (std::size_t i = 0; i < row.size(); ++i) out << (i ? "," : "") << row[i];
    out << "\n";
  }
  return out.str();
}

void export_csv(const Library& lib, const std::string& path) { write_atomically(path, to_csv(lib)); }

}  // namespace grains::library
