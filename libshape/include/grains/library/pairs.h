// Posed shape pairs as JSON lines, the input of `grains contact` (docs/contact.md):
//   {"a": {"shape": {"r": [6], "eps": [2]}, "position": [3], "orientation": [w,x,y,z]}, "b": {...}}
// and the previous results it may warm-start from ({"normal": [3], ...} per line).
// Every number goes through grains/shape/validate.h; errors are InputError naming
// FILE:LINE, the key, the value and the supported range.
#pragma once

#include <array>
#include <istream>
#include <string>
#include <vector>

#include "grains/shape/posed_shape.h"

namespace grains::library {

struct PairBody {
  std::array<double, 8> shape{};  // rx+ rx- ry+ ry- rz+ rz- e1 e2, inside the supported range
  Vec3 position = Vec3::Zero();   // mass centre in the world
  Quat orientation = Quat::Identity();  // shape axes -> world axes, normalised
};
struct PosedPair {
  PairBody a, b;
};

// Blank lines are skipped. Throws InputError for a line that is not a pair, and for a
// stream that holds no pair at all or fails while being read.
std::vector<PosedPair> read_pairs(std::istream& in, const std::string& name);
// The same from a file, which must be a non-empty regular file (`option` names it).
std::vector<PosedPair> read_pairs_file(const std::string& path, const std::string& option = "--pairs");

// One finite "normal" per non-blank line.
std::vector<Vec3> read_normals(std::istream& in, const std::string& name);
std::vector<Vec3> read_normals_file(const std::string& path, const std::string& option = "--warm");

}  // namespace grains::library
