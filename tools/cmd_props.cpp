// grains props --shape "rx+,rx-,ry+,ry-,rz+,rz-,e1,e2" [--density RHO]
// One JSON object: closed-form mass properties, exact bounds and the surface area.
#include <cmath>
#include <iostream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "grains/shape/bounds.h"
#include "grains/shape/mass_properties.h"
#include "grains/shape/surface.h"
#include "grains/shape/validate.h"

namespace {

using grains::Mat3;
using grains::Vec3;

nlohmann::ordered_json vec(const Vec3& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::ordered_json mat(const Mat3& m) {
  return {{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}};
}

struct PropsOptions {
  std::string shape;
  double density = 1.0;
};

void run(const PropsOptions& o) {
  grains::validate::density(o.density, "--density");
  const auto shape = grains::validate::parse_shape(o.shape, "--shape");
  const auto mp = grains::mass_properties(shape, o.density);
  const auto area = grains::surface_area_estimate(shape);
  const auto box = grains::aabb(shape, Mat3::Identity(), mp.mass_centre);
  nlohmann::ordered_json j;
  j["shape"] = shape.params();
  j["kind"] = grains::to_string(shape.kind());
  j["density"] = o.density;
  j["volume"] = mp.volume;
  j["mass"] = mp.mass;
  j["mass_centre"] = vec(mp.mass_centre);
  j["inertia"] = mat(mp.inertia);
  j["principal_moments"] = vec(mp.principal_moments);
  j["principal_axes"] = mat(mp.principal_axes);
  j["bounding_radius"] = grains::bounding_radius(shape, mp.mass_centre);
  j["surface_area"] = area.area;
  j["surface_area_error"] = area.error_estimate;
  j["aabb"] = {{"min", vec(box.min)}, {"max", vec(box.max)}};
  std::cout << j.dump(2) << std::endl;
}

void setup(CLI::App& sub) {
  auto o = std::make_shared<PropsOptions>();
  sub.add_option("--shape", o->shape, "rx+,rx-,ry+,ry-,rz+,rz-,e1,e2 (supported ranges: docs/shape.md)")->required();
  sub.add_option("--density", o->density, "density RHO (default 1)");
  sub.footer(
      "Prints one JSON object: volume, mass, mass_centre (shape frame, geometric-centre origin),\n"
      "inertia (about the mass centre, shape axes), principal_moments (ascending), principal_axes\n"
      "(columns), bounding_radius (about the mass centre, never below the true value), surface_area\n"
      "(tanh-sinh quadrature, ~1e-10 relative) and aabb (unrotated shape, about the mass centre).");
  sub.callback([o] { run(*o); });
}

const grains::cli::Registrar reg("props", "mass properties, bounds and surface area of one shape (JSON)", &setup);

}  // namespace
