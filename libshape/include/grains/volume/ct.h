// From a labelled CT volume to a fitted library: every grain's surface fitted with the same
// code path as `grains fit` (library::particle_from_scan), with its label, its pose in the
// specimen frame, its fit report, and descriptors from the voxels, the surface and the fit.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "grains/fit/fit.h"
#include "grains/library/library.h"
#include "grains/volume/grains.h"
#include "grains/volume/volume.h"

namespace grains::volume {

struct CtOptions {
  std::uint32_t background = 0;
  std::int64_t min_voxels = 100;  // smaller labels are left out and counted
  bool include_cut = false;       // grains touching the image border are left out by default
  SurfaceOptions surface;
  fit::FitOptions fit;
  int threads = 0;                // grains processed at once (0: all cores)
};

struct CtFailure {
  std::uint32_t label = 0;
  std::string message;
};

struct CtResult {
  library::Library library;       // particles in label order; id "label-N"
  std::size_t labels = 0;         // distinct labels other than the background
  std::size_t small = 0;          // left out: fewer than min_voxels voxels
  std::size_t cut = 0;            // cut by the image border (left out unless include_cut)
  std::vector<std::uint32_t> cut_labels, small_labels;
  std::vector<CtFailure> failures;  // fits or surfaces that failed (the others go on)
  double seconds = 0;
};

// `progress(done, total)` is called once with done = 0, then after each grain (from worker
// threads, serialised).
CtResult ct_library(const LabelVolume& v, const CtOptions& options,
                    const std::function<void(std::size_t, std::size_t)>& progress = {});

// One grain: surface, scan checks, fit, descriptors; throws what the steps throw.
library::Particle ct_particle(const LabelVolume& v, const LabelBox& box, const CtOptions& options);

}  // namespace grains::volume
