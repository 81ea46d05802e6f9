// Scene files (TOML; every key in docs/scene.md): domain, materials, contact law, walls,
// particles (library, lattice, random placement, by count or volume fraction, size
// distributions), effects for all stages, stages (own effects, stop condition), outputs.
// Everything is checked before anything runs: an unknown key, a wrong type, a missing file
// or an impossible value is a SceneError naming the file, line and key.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/dem/stage.h"

namespace grains::dem {

class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OutputOptions {
  std::string dir;                    // run folder ("" : beside nothing; the CLI's -o wins)
  std::int64_t csv_every = 100;       // steps between rows of series.csv (0: none)
  std::int64_t vtk_every = 0;         // steps between VTK frames (0: none; first/last of stages too)
  std::int64_t checkpoint_every = 0;  // steps between checkpoints (0: only at the end of stages)
  bool vtk_contacts = true;
  int surface_resolution = 0;         // > 0: also triangulated surfaces in the VTK series
  bool progress = true;
};

struct Scene {
  std::string path;
  std::uint64_t hash = 0;  // of the file's text: a checkpoint remembers which scene it belongs to
  Simulation sim;
  OutputOptions output;
  std::vector<std::string> warnings;  // e.g. a dt above the safe fraction of the critical step
  double critical_dt = 0;
};

// Reads, validates and builds the scene (particles generated, world initialised).
// `overrides` ("PATH=VALUE", `grains run --set`) replace or add single values of the parsed
// file before it is read, PATH in toml++ path syntax (particles[0].count,
// stages[2].stop.time, stages[2].effects[0].mode) and VALUE a TOML value (300, 2.5,
// "undrained", [1, 2]): the way tests and benches run a shipped scene smaller or longer
// without a copy of its text. The parent of PATH must exist, or be a top-level table the
// file leaves out (then made empty); every value is then checked like the file's own.
Scene load_scene(const std::string& path, const std::vector<std::string>& overrides = {});
// The same from text; `name` stands for the file in messages and relative paths resolve
// against `base_dir`.
Scene load_scene_text(const std::string& text, const std::string& name, const std::string& base_dir = ".",
                      const std::vector<std::string>& overrides = {});

std::uint64_t fnv1a(const std::string& text);

}  // namespace grains::dem
