// The particle library: one versioned JSON file of grains, each a poly-superellipsoid with
// its pose in the scan it came from, its mass properties, descriptors and fit report.
// Format, every key: docs/library.md.
//
//   {"format": "grains-library", "version": 1, "info": {...}, "particles": [
//     {"id": "...", "source": "...",
//      "shape": {"r": [rx+, rx-, ry+, ry-, rz+, rz-], "eps": [e1, e2]},
//      "pose": {"centre": [x, y, z], "quaternion": [w, x, y, z]},
//      "properties": {"volume": V, "mass_centre": [..], "inertia": [[..],[..],[..]]},
//      "descriptors": {...}, "fit": {...}}]}
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include "grains/fit/fit.h"
#include "grains/shape/mass_properties.h"
#include "grains/shape/poly_superellipsoid.h"

namespace grains::library {

inline constexpr const char* kFormat = "grains-library";
inline constexpr int kVersion = 1;

// Thrown for unreadable or invalid library files; what() names the file, the particle
// index (and id when known) and the key.
class LibraryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Pose {
  // Geometric centre of the shape (origin of the shape frame) in the scan's frame.
  Vec3 centre = Vec3::Zero();
  // Rotation shape frame -> scan frame; stored as [w, x, y, z], unit.
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// Unit-density mass properties in the shape frame (multiply by the density for mass and
// inertia): mass_centre relative to the geometric centre, inertia about the mass centre.
struct Properties {
  double volume = 0;
  Vec3 mass_centre = Vec3::Zero();
  Mat3 inertia = Mat3::Zero();
};
Properties properties_of(const PolySuperellipsoid& shape);

struct Particle {
  std::string id;
  std::string source;  // scan file the grain was fitted from, or "generated"
  // The grain's label in the CT volume it was extracted from (`grains ct`); its pose is then
  // in that volume's specimen frame (docs/ct.md).
  std::optional<std::int64_t> label;
  PolySuperellipsoid shape = PolySuperellipsoid::sphere(1.0);
  Pose pose;
  Properties properties;
  nlohmann::json descriptors = nlohmann::json::object();  // morphology descriptors (open set)
  std::optional<fit::FitReport> fit;                      // absent for generated grains
};

struct Library {
  nlohmann::json info = nlohmann::json::object();  // free provenance (generator, seed, ...)
  std::vector<Particle> particles;
  // The particle with this id, or nullptr.
  const Particle* find(const std::string& id) const;
};

// Build a particle from a fit: pose from the fit, properties from the closed form.
Particle particle_from_fit(std::string id, std::string source, const fit::FitResult& fit);

// Reads and validates a library file. Throws LibraryError ("FILE: particles[3] (id "x"):
// key shape.eps: ...") for unreadable files, JSON syntax errors (with line), a wrong format
// or version, missing or mistyped keys, invalid shapes, non-unit quaternions and duplicate ids.
Library read_library(const std::string& path);
// Parse from JSON text/value; `name` is used in error messages in place of a file name.
Library library_from_json(const nlohmann::json& j, const std::string& name);

// Writes atomically: to a temporary file beside `path`, then renamed over it. Throws
// LibraryError if the file cannot be written (the old file, if any, is left untouched).
void write_library(const Library& lib, const std::string& path);
nlohmann::json to_json(const Library& lib);
nlohmann::json to_json(const Particle& p);
nlohmann::json to_json(const fit::FitReport& r);
fit::FitReport fit_report_from_json(const nlohmann::json& j, const std::string& where);

// The flat table: one row per particle, the columns of csv_header().
std::vector<std::string> csv_header();
std::string to_csv(const Library& lib);
// Writes to_csv() atomically.
void export_csv(const Library& lib, const std::string& path);

// Equivalent-volume sphere diameter (6V/pi)^(1/3).
double equivalent_diameter(double volume);

}  // namespace grains::library
