// Effects: everything the step does beyond integration and contacts (gravity, damping,
// servo walls, radius expansion, velocity resets, ...). Each effect declares the phases it
// takes part in (LAMMPS' setmask); a stage builds one list per phase once, so an effect a
// stage does not list is never called and allocates nothing.
//
// Adding an effect touches only its own file (libdem/src/dem/effects/NAME.cpp) and its test:
// a class deriving from Effect with a plain `Options` struct, a static
// `check(const Options&)` returning every error of the options (the one place they are
// validated), and a RegisterEffect at the end of the file that reads the options through an
// OptionReader and builds the effect with make_checked (see effects/local_damping.cpp). The
// scene reader finds the effect by its key; nothing else lists the effects. The class needs a
// header only if other code uses it by name.
#pragma once

#include <bit>
#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::dem {

class World;

// Where in World::step an effect is called (see world.h for the step, in order).
enum Phase : unsigned {
  BeforeStep = 1u << 0,  // before the first half kick: set wall velocities, grow shapes, reset velocities
  Force = 1u << 1,       // after contact forces: add body forces (gravity, drag)
  Damping = 1u << 2,     // after all forces: modify them (Cundall local damping)
  AfterStep = 1u << 3,   // after the second half kick: measure (velocities and positions agree)
};
inline constexpr unsigned kPhaseCount = 4;
// A phase's place in the step, 0 .. kPhaseCount - 1 (the index of its bit).
constexpr unsigned phase_index(Phase phase) { return static_cast<unsigned>(std::countr_zero(static_cast<unsigned>(phase))); }
const char* phase_name(unsigned phase_index);

class Effect {
 public:
  virtual ~Effect() = default;
  // The scene keyword (`type = "..."`), also the name in --profile output.
  virtual const char* name() const = 0;
  virtual unsigned phases() const = 0;
  // Once when a stage that lists the effect starts, after the world is initialised; create
  // the columns only this effect needs here.
  virtual void attach(World&) {}
  virtual void before_step(World&) {}
  virtual void force(World&) {}
  virtual void damping(World&) {}
  virtual void after_step(World&) {}
  // Potential energy this effect's field stores (gravity), for the energy series.
  virtual double potential_energy(const World&) const { return 0; }
  // For the stop condition `converged = true`: has the effect reached its target (a servo
  // its stress)? Effects with no target are always converged.
  virtual bool converged(const World&) const { return true; }
  // A one-line status for logs (e.g. the servo's stresses).
  virtual std::string status(const World&) const { return {}; }
  // Checkpoints: the effect's own evolving state (not its options, which come from the scene).
  virtual void save(std::ostream&) const {}
  virtual void load(std::istream&) {}
  // Particles were re-ordered (spatial sort): new index k holds old particle perm[k].
  virtual void permute(const std::vector<std::uint32_t>&) {}
  // The run folder, for effects that write their own files (triaxial_measure); called by
  // RunOutput before the run starts.
  virtual void set_output_dir(const std::string&) {}
  // Checks what the effect refers to in a built world (wall names, a box) before any stage
  // runs, so that a scene fails when it is read, not mid-run; throws std::invalid_argument.
  virtual void validate(const World&) const {}
};

// One error of an effect's options: the key it concerns ("" : the options as a whole) and
// what is wrong ("= -1 must be > 0").
struct OptionError {
  std::string key;
  std::string message;
};
using OptionErrors = std::vector<OptionError>;
// "KEY MESSAGE; KEY MESSAGE": the errors as one line, for callers without a file to point at.
std::string to_string(const OptionErrors& errors);
// A number as option messages show it ("= 1.5 must be ...").
std::string option_value(double v);

// Reads one effect's options, key by key, from wherever they are written (the scene module
// implements it over a TOML table, remembering the keys asked for, so that any other key is
// reported as unknown). A missing key without a default, a value of the wrong type or a
// non-finite number is reported by the reader itself, naming the key and its place.
class OptionReader {
 public:
  virtual ~OptionReader() = default;
  virtual bool has(const std::string& key) const = 0;
  virtual bool is_array(const std::string& key) const = 0;
  virtual double number(const std::string& key, std::optional<double> def = {}) = 0;
  virtual std::int64_t integer(const std::string& key, std::optional<std::int64_t> def = {}) = 0;
  virtual bool boolean(const std::string& key, bool def) = 0;
  virtual std::string string(const std::string& key, std::optional<std::string> def = {}) = 0;
  // One of `allowed`.
  virtual std::string choice(const std::string& key, const std::vector<std::string>& allowed,
                             std::optional<std::string> def = {}) = 0;
  virtual Vec3 vec3(const std::string& key, std::optional<Vec3> def = {}) = 0;
  // An array of min_len..max_len numbers.
  virtual std::vector<double> numbers(const std::string& key, std::size_t min_len, std::size_t max_len) = 0;
  // A string or an array of strings.
  virtual std::vector<std::string> strings(const std::string& key) = 0;
  // One [x, y, z] or an array of them.
  virtual std::vector<Vec3> vec3s(const std::string& key) = 0;
  // Reports an error of `key` ("" : of the options as a whole) at its place; does not return.
  [[noreturn]] virtual void bad(const std::string& key, const std::string& message) = 0;
};

// The effect registry: scene key -> a function that reads the options and builds the effect.
using EffectFactory = std::unique_ptr<Effect> (*)(OptionReader&);
// A namespace-scope `const RegisterEffect r("key", factory);` in the effect's file registers
// it before main() (the engine's library is linked whole, so no such object is dropped).
struct RegisterEffect {
  RegisterEffect(const char* key, EffectFactory make);
};
// The factory of `key`, or nullptr.
EffectFactory find_effect(const std::string& key);
// Every registered key, sorted.
std::vector<std::string> effect_keys();

// Builds effect E from options read by `r`, after E::check: the first error goes to r.bad.
template <class E>
std::unique_ptr<Effect> make_checked(OptionReader& r, typename E::Options o) {
  const OptionErrors errors = E::check(o);
  if (!errors.empty()) r.bad(errors.front().key, errors.front().message);
  return std::make_unique<E>(std::move(o));
}

}  // namespace grains::dem
