// The effect registry (effects register themselves from their own files) and what the
// effects share: option messages, walls by name.
#include <algorithm>
#include <map>
#include <sstream>
#include <stdexcept>

#include "grains/dem/effects.h"
#include "grains/dem/world.h"

namespace grains::dem {

namespace {
// Built on first use: registrations run during static initialisation, in any order.
std::map<std::string, EffectFactory>& registry() {
  static std::map<std::string, EffectFactory> r;
  return r;
}
}  // namespace

RegisterEffect::RegisterEffect(const char* key, EffectFactory make) {
  if (!registry().emplace(key, make).second) throw std::logic_error(std::string("effect '") + key + "' registered twice");
}

EffectFactory find_effect(const std::string& key) {
  const auto it = registry().find(key);
  return it == registry().end() ? nullptr : it->second;
}

std::vector<std::string> effect_keys() {
  std::vector<std::string> keys;
  for (const auto& [k, f] : registry()) keys.push_back(k);
  return keys;
}

std::string option_value(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

std::string to_string(const OptionErrors& errors) {
  std::string s;
  for (const OptionError& e : errors) s += (s.empty() ? "" : "; ") + (e.key.empty() ? e.message : e.key + " " + e.message);
  return s;
}

int find_wall(const World& w, const std::string& name) {
  for (std::size_t k = 0; k < w.walls().size(); ++k)
    if (w.wall(k).name == name) return static_cast<int>(k);
  return -1;
}

std::vector<int> find_walls(const World& w, const std::vector<std::string>& names, const std::string& effect,
                            bool planes_only) {
  std::vector<int> idx;
  for (const std::string& name : names) {
    const int k = find_wall(w, name);
    if (k < 0) throw std::invalid_argument(effect + ": no wall named '" + name + "'");
    if (planes_only && w.wall(k).kind != Wall::Kind::Plane)
      throw std::invalid_argument(effect + ": wall '" + name + "' is not a plane");
    idx.push_back(k);
  }
  return idx;
}

}  // namespace grains::dem
