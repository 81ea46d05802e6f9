// Checkpoints: a versioned binary snapshot of everything the step reads (particles, shapes
// with their scales, materials, walls, neighbour list with contact history, effect states,
// stage position). Resuming from one continues bit-identically for the same thread count
// (in fact for any thread count: the reduction order does not depend on it).
// Written to a temporary file beside the target and renamed over it, so a run killed while
// writing leaves the previous checkpoint intact.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/dem/stage.h"

namespace grains::dem {

// 2: adds the outputs' positions (run_output's series row counts) before the trailer.
// 3: adds the facet walls' contact slots (mesh_wall.h) after the plane contacts.
// 4: adds per wall its angular velocity, pivot and orientation (turning mesh walls); a
//    version 1-3 file loads with the identity orientation (no mesh turned before 4).
// 5: adds the pairs' proven gaps (PairStore::gap) after the mesh contact slots.
// 6: adds the pairs' support caches (PairStore::cache, empty unless reuse is on) after the
//    gaps, and the step counters' reuse fields.
// 7: adds the plane walls' support caches (PlaneContacts::cache, empty unless reuse is on)
//    after the step counters.
// 8: adds the pairs' carried contacts (PairStore::carry, empty unless carry_steps > 1).
// 9: adds the numerical options the run ran with (carry, detector, broad phase) after the
//    stage position; resuming the same scene keeps them (a version 1-8 file: carry_steps 1).
// 10: the same fields, followed by a 64-bit checksum of every byte before it; loading checks
//    it before reading anything (a damaged file is refused, exit 2 in `grains run`).
//    Versions 1-9 have none and still load; every count in any version is bounded by the
//    bytes left in the file before it is allocated, and the indices are checked.
inline constexpr std::uint32_t kCheckpointVersion = 10;

class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// scene_hash: fnv1a of the scene text (load refuses a checkpoint of another scene unless 0).
// `outputs`: an opaque record of how far the run's appended outputs had got when the
// checkpoint was taken (RunOutput uses it to cut them back on resume), stored verbatim.
void save_checkpoint(const std::string& path, const Simulation& sim, std::uint64_t scene_hash,
                     const std::string& outputs = {});
// `sim` must come from the same scene (same stages and effects); its world is replaced.
// `outputs` (if given) receives the record saved with it (empty for a version-1 file).
// Whose numerical options (carry, detector, broad phase) a resumed run takes.
enum class ResumeNumerics {
  Run,    // the checkpoint's: a build whose defaults changed since the run began continues
          // it as it ran (the default)
  Scene,  // the scene's as this build reads it (its keys, this build's defaults): a
          // deliberate change from here on, e.g. at a stage boundary
};
// With scene_hash given, `numerics` decides (above); `notes` (if given) gets one line per
// option where the two differ, saying which value the run goes on with. With scene_hash 0
// the scene's options stand.
void load_checkpoint(const std::string& path, Simulation& sim, std::uint64_t scene_hash,
                     std::string* outputs = nullptr, std::vector<std::string>* notes = nullptr,
                     ResumeNumerics numerics = ResumeNumerics::Run);

}  // namespace grains::dem
