// grains contact: contact detection for posed pairs read from a JSON-lines file.
//   grains contact --pairs PAIRS.jsonl [--method hybrid|lm|gjk] [--eps-l X] [--eps-m X] [--eps-t X]
//                  [--eps-c X] [--warm PREVIOUS.jsonl] [--single-start]
// One input line per pair:
//   {"a": {"shape": {"r": [6], "eps": [2]}, "position": [3], "orientation": [w,x,y,z]}, "b": {...}}
// (position: the mass centre in the world; orientation: shape axes -> world axes).
// One output line per pair on stdout, in input order:
//   {"touching", "depth", "normal", "point_a", "point_b", "iterations", "support_calls",
//    "method", "status"}
// --warm takes a previous output of this command and starts each pair from its normal.
#include <iostream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "grains/contact/contact.h"
#include "grains/library/pairs.h"
#include "grains/shape/mass_properties.h"

namespace grains::cli {
namespace {

using nlohmann::json;

struct Args {
  std::string pairs, warm, method = "hybrid";
  double eps_l = contact::Options{}.eps_l, eps_m = contact::Options{}.eps_m, eps_c = contact::Options{}.eps_c,
         eps_t = contact::Options{}.eps_t;
  bool single_start = false;  // contact::Options::cold_multistart off
};

struct Body {
  std::size_t shape = 0;  // index into the shape table
  Vec3 position;
  Quat q;
};

struct ShapeTable {
  std::vector<std::unique_ptr<PolySuperellipsoid>> shapes;
  std::vector<Vec3> centres;
  std::vector<contact::Bound> bounds;  // the prefilter's exact bound, once per distinct shape
  std::map<std::array<double, 8>, std::size_t> index;
  std::size_t get(const std::array<double, 8>& p) {
    auto it = index.find(p);
    if (it != index.end()) return it->second;
    shapes.push_back(std::make_unique<PolySuperellipsoid>(PolySuperellipsoid::from_params(p)));
    centres.push_back(mass_properties(*shapes.back()).mass_centre);
    bounds.push_back(contact::bound(*shapes.back(), centres.back()));
    index.emplace(p, shapes.size() - 1);
    return shapes.size() - 1;
  }
};

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

void run(const Args& args) {
  contact::Options opt;
  if (args.method == "hybrid") opt.algorithm = contact::Options::Algorithm::Hybrid;
  else if (args.method == "lm") opt.algorithm = contact::Options::Algorithm::LM;
  else if (args.method == "gjk") opt.algorithm = contact::Options::Algorithm::GJK;
  else throw Exit(BadInput, "--method \"" + args.method + "\": expected hybrid, lm or gjk");
  opt.eps_l = args.eps_l, opt.eps_m = args.eps_m, opt.eps_c = args.eps_c, opt.eps_t = args.eps_t;
  opt.cold_multistart = !args.single_start;
  std::string why;
  if (!opt.is_valid(&why)) throw Exit(BadInput, "bad tolerance: " + why);

  ShapeTable table;
  std::vector<std::pair<Body, Body>> pairs;
  for (const auto& p : library::read_pairs_file(args.pairs, "--pairs")) {
    auto body = [&](const library::PairBody& x) { return Body{table.get(x.shape), x.position, x.orientation}; };
    pairs.emplace_back(body(p.a), body(p.b));
  }
  std::vector<Vec3> warm;
  if (!args.warm.empty()) {
    warm = library::read_normals_file(args.warm, "--warm");
    if (warm.size() != pairs.size())
      throw Exit(BadInput, "--warm " + args.warm + " has " + std::to_string(warm.size()) + " results for " +
                               std::to_string(pairs.size()) + " pairs in " + args.pairs);
  }

  std::ostringstream out;
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const auto& [ba, bb] = pairs[i];
    const PosedShape a(*table.shapes[ba.shape], table.centres[ba.shape], ba.position, ba.q);
    const PosedShape b(*table.shapes[bb.shape], table.centres[bb.shape], bb.position, bb.q);
    Vec3 wn = warm.empty() ? Vec3::Zero() : warm[i];
    const contact::Result r = contact::collide(a, b, opt, &wn, &table.bounds[ba.shape], &table.bounds[bb.shape]);
    nlohmann::ordered_json o;
    o["touching"] = r.touching;
    o["depth"] = r.depth;
    o["normal"] = vec(r.normal);
    o["point_a"] = vec(r.point_a);
    o["point_b"] = vec(r.point_b);
    o["iterations"] = r.iterations;
    o["support_calls"] = r.support_calls;
    o["method"] = contact::to_string(r.method);
    o["status"] = contact::to_string(r.status);
    out << o.dump() << "\n";
  }
  std::cout << out.str();
  std::cout.flush();
}

void setup(CLI::App& sub) {
  auto args = std::make_shared<Args>();
  sub.add_option("--pairs", args->pairs, "JSON lines: one {\"a\": body, \"b\": body} per line")->required();
  sub.add_option("--method", args->method, "hybrid (default), lm or gjk");
  sub.add_option("--eps-l", args->eps_l, "LM: 1 - |d.c|/|d| tolerance (seed eq. 33a)");
  sub.add_option("--eps-m", args->eps_m, "LM: step / normal angle tolerance, rad (seed eq. 33b)");
  sub.add_option("--eps-t", args->eps_t, "LM: support points' tangential offset / pair size tolerance (0: eps_l only)");
  sub.add_option("--eps-c", args->eps_c, "GJK: |v|^2 - v.w < eps_c |v|^2 (seed eq. 34)");
  sub.add_flag("--single-start", args->single_start,
               "hybrid: no second starts from the axes for cold pairs of pointed shapes (faster, and in rare "
               "shallow overlaps deeper than the true depth: docs/contact.md)");
  sub.add_option("--warm", args->warm, "a previous output of this command: its normals warm-start each pair");
  sub.callback([args] { run(*args); });
}

const Registrar reg("contact", "contact detection for posed shape pairs (JSON lines in, JSON lines out)", &setup);

}  // namespace
}  // namespace grains::cli
