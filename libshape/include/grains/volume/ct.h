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
  // ct_library_streamed: the most z slices held at once (the whole path holds dims[2]).
  std::int64_t peak_slices = 0;
};

// `progress(done, total)` is called once with done = 0, then after each grain (from worker
// threads, serialised).
CtResult ct_library(const LabelVolume& v, const CtOptions& options,
                    const std::function<void(std::size_t, std::size_t)>& progress = {});

// The same library from a volume file without holding it whole: a first pass over its slices
// collects every label's box and moments (LabelBoxScanner); a second pass keeps only the slices
// that grains not yet handed out still need, and hands each grain to a worker as soon as its
// padded box is in. Memory: about the largest grain's padded z extent plus the z span of the
// grains in flight, times one slice. Throws VolumeError for an unreadable file (before any fit
// when the damage is found by the first pass); `header` (if given) receives the volume's.
CtResult ct_library_streamed(const std::string& path, const ReadOptions& read, const CtOptions& options,
                             const std::function<void(std::size_t, std::size_t)>& progress = {},
                             LabelVolume* header = nullptr);

// One grain: surface, scan checks, fit, descriptors; throws what the steps throw.
library::Particle ct_particle(const LabelVolume& v, const LabelBox& box, const CtOptions& options);
// The same from the volume's geometry and the slices of the grain's padded box (grain_surface).
library::Particle ct_particle(const LabelVolume& geometry, const SliceSource& slice, const LabelBox& box,
                              const CtOptions& options);

}  // namespace grains::volume
