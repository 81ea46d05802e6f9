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
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "grains/contact/contact.h"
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

[[noreturn]] void bad(const std::string& file, long line, const std::string& what) {
  throw Exit(BadInput, file + ":" + std::to_string(line) + ": " + what);
}

std::vector<double> numbers(const json& j, const char* key, std::size_t n, const std::string& where,
                            const std::string& file, long line) {
  if (!j.contains(key)) bad(file, line, where + "." + key + " is missing");
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != n)
    bad(file, line, where + "." + key + " must be an array of " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (const json& x : v) {
    if (!x.is_number()) bad(file, line, where + "." + key + " holds a non-number: " + x.dump());
    out.push_back(x.get<double>());
  }
  return out;
}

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

Body parse_body(const json& j, const char* name, ShapeTable& table, const std::string& file, long line) {
  if (!j.contains(name) || !j.at(name).is_object()) bad(file, line, std::string("\"") + name + "\" must be an object");
  const json& o = j.at(name);
  const std::string where = name;
  if (!o.contains("shape") || !o.at("shape").is_object()) bad(file, line, where + ".shape must be an object");
  const auto r = numbers(o.at("shape"), "r", 6, where + ".shape", file, line);
  const auto e = numbers(o.at("shape"), "eps", 2, where + ".shape", file, line);
  const auto p = numbers(o, "position", 3, where, file, line);
  const auto q = numbers(o, "orientation", 4, where, file, line);
  Body b;
  try {
    b.shape = table.get({r[0], r[1], r[2], r[3], r[4], r[5], e[0], e[1]});
  } catch (const ShapeError& err) {
    bad(file, line, where + ".shape: " + err.what());
  }
  b.position = Vec3(p[0], p[1], p[2]);
  if (!b.position.allFinite()) bad(file, line, where + ".position is not finite");
  b.q = Quat(q[0], q[1], q[2], q[3]);
  const double qn = b.q.norm();
  if (!(qn > 1e-12) || !std::isfinite(qn)) bad(file, line, where + ".orientation must be a nonzero finite quaternion [w, x, y, z]");
  b.q.normalize();
  return b;
}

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

  std::ifstream in(args.pairs);
  if (!in) throw Exit(BadInput, "cannot open --pairs file " + args.pairs);
  ShapeTable table;
  std::vector<std::pair<Body, Body>> pairs;
  std::string text;
  long line = 0;
  while (std::getline(in, text)) {
    ++line;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    json j;
    try {
      j = json::parse(text);
    } catch (const json::parse_error& e) {
      bad(args.pairs, line, std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) bad(args.pairs, line, "a pair must be a JSON object {\"a\": ..., \"b\": ...}");
    Body a = parse_body(j, "a", table, args.pairs, line);
    Body b = parse_body(j, "b", table, args.pairs, line);
    pairs.emplace_back(a, b);
  }

  std::vector<Vec3> warm;
  if (!args.warm.empty()) {
    std::ifstream w(args.warm);
    if (!w) throw Exit(BadInput, "cannot open --warm file " + args.warm);
    long wl = 0;
    while (std::getline(w, text)) {
      ++wl;
      if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
      json j;
      try {
        j = json::parse(text);
      } catch (const json::parse_error& e) {
        bad(args.warm, wl, std::string("not valid JSON: ") + e.what());
      }
      if (!j.is_object()) bad(args.warm, wl, "expected a result object with \"normal\"");
      const auto n = numbers(j, "normal", 3, "result", args.warm, wl);
      warm.emplace_back(n[0], n[1], n[2]);
      if (!warm.back().allFinite()) bad(args.warm, wl, "normal is not finite");
    }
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
