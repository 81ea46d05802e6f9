#include "grains/library/pairs.h"

#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "grains/shape/validate.h"

namespace grains::library {
namespace {

using nlohmann::json;

struct Line {
  const std::string& file;
  long number;
  [[noreturn]] void bad(const std::string& what) const {
    throw InputError(file + ":" + std::to_string(number) + ": " + what);
  }
  std::string at(const std::string& key) const { return file + ":" + std::to_string(number) + ": " + key; }
};

template <std::size_t N>
std::array<double, N> numbers(const json& j, const char* key, const std::string& where, const Line& line) {
  auto it = j.find(key);
  if (it == j.end()) line.bad(where + "." + key + " is missing");
  if (!it->is_array() || it->size() != N)
    line.bad(where + "." + key + " must be an array of " + std::to_string(N) + " numbers, found " + it->dump());
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    const json& x = (*it)[i];
    if (!x.is_number()) line.bad(where + "." + key + "[" + std::to_string(i) + "] is not a number: " + x.dump());
    out[i] = x.get<double>();
    if (!std::isfinite(out[i])) line.bad(where + "." + key + "[" + std::to_string(i) + "] is not finite");
  }
  return out;
}

PairBody body(const json& j, const char* name, const Line& line) {
  auto it = j.find(name);
  if (it == j.end() || !it->is_object()) line.bad(std::string("\"") + name + "\" must be an object");
  const json& o = *it;
  const std::string where = name;
  auto s = o.find("shape");
  if (s == o.end() || !s->is_object()) line.bad(where + ".shape must be an object");
  const auto r = numbers<6>(*s, "r", where + ".shape", line);
  const auto e = numbers<2>(*s, "eps", where + ".shape", line);
  PairBody b;
  b.shape = {r[0], r[1], r[2], r[3], r[4], r[5], e[0], e[1]};
  validate::shape_params(b.shape, line.at(where + ".shape"));
  const auto p = numbers<3>(o, "position", where, line);
  for (int k = 0; k < 3; ++k) validate::coordinate(p[k], line.at(where + ".position[" + std::to_string(k) + "]"));
  b.position = Vec3(p[0], p[1], p[2]);
  const auto q = numbers<4>(o, "orientation", where, line);
  b.orientation = Quat(q[0], q[1], q[2], q[3]);
  const double qn = b.orientation.norm();
  if (!(qn > 1e-12) || !std::isfinite(qn))
    line.bad(where + ".orientation must be a nonzero finite quaternion [w, x, y, z]");
  b.orientation.normalize();
  return b;
}

// Calls per_line(json, Line) for each non-blank line; returns the number of such lines.
template <class F>
long each_json_line(std::istream& in, const std::string& name, F per_line) {
  std::string text;
  long number = 0, used = 0;
  while (std::getline(in, text)) {
    ++number;
    if (text.find_first_not_of(" \t\r") == std::string::npos) continue;
    const Line line{name, number};
    json j;
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {  // parse_error, or out_of_range for 1e400
      line.bad(std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) line.bad("expected a JSON object, found " + std::string(j.type_name()));
    per_line(j, line);
    ++used;
  }
  // getline also stops, silently, on a read error.
  if (in.bad()) throw InputError(name + ": read error after line " + std::to_string(number));
  return used;
}

}  // namespace

std::vector<PosedPair> read_pairs(std::istream& in, const std::string& name) {
  std::vector<PosedPair> out;
  each_json_line(in, name, [&](const json& j, const Line& line) { out.push_back({body(j, "a", line), body(j, "b", line)}); });
  if (out.empty()) throw InputError(name + ": no pairs (only blank lines)");
  return out;
}

std::vector<PosedPair> read_pairs_file(const std::string& path, const std::string& option) {
  validate::input_file(path, option);
  std::ifstream in(path, std::ios::binary);
  return read_pairs(in, path);
}

std::vector<Vec3> read_normals(std::istream& in, const std::string& name) {
  std::vector<Vec3> out;
  each_json_line(in, name, [&](const json& j, const Line& line) {
    const auto n = numbers<3>(j, "normal", "result", line);
    out.emplace_back(n[0], n[1], n[2]);
  });
  return out;
}

std::vector<Vec3> read_normals_file(const std::string& path, const std::string& option) {
  validate::input_file(path, option);
  std::ifstream in(path, std::ios::binary);
  return read_normals(in, path);
}

}  // namespace grains::library
