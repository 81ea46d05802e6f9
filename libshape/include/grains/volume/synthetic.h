// Synthetic labelled volumes with a known truth: random poly-superellipsoid grains (shapes and
// poses recorded) voxelised with partial volumes, blurred, made noisy, thresholded and
// labelled as a segmentation would, some of them touching. Definitions: docs/ct.md.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Geometry>

#include "grains/library/library.h"
#include "grains/shape/poly_superellipsoid.h"
#include "grains/volume/volume.h"

namespace grains::volume {

struct SyntheticGrain {
  std::uint32_t label = 0;
  PolySuperellipsoid shape = PolySuperellipsoid::sphere(1.0);
  Vec3 centre = Vec3::Zero();  // geometric centre (shape-frame origin), physical units
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // shape -> specimen
  bool cut_by_border = false;  // some of it lies outside the image
};

struct VoxeliseOptions {
  int supersample = 3;        // sub-samples per axis for voxels near a surface (partial volume)
  double blur_sigma = 0.7;    // Gaussian blur of the grey image, in voxels (0: none)
  double noise_sigma = 0.08;  // Gaussian noise added to the grey image (grain = 1, pore = 0)
  std::uint64_t seed = 1;
};

// The segmentation a user would get from a CT scan of `grains`: grey = sum of the grains'
// partial-volume occupancies, blurred and noisy, thresholded at 1/2; each solid voxel takes the
// label of the grain occupying most of it (or of its 26 neighbours' majority owner when the
// blur alone made it solid); everything else is 0.
LabelVolume voxelise(const std::vector<SyntheticGrain>& grains, const std::array<std::int64_t, 3>& dims,
                     const Vec3& spacing, const Vec3& origin, const VoxeliseOptions& options = {});

struct SpecimenOptions {
  std::array<std::int64_t, 3> dims{96, 96, 96};
  double voxel_size = 1.0;             // physical units per voxel (isotropic)
  double voxels_per_diameter = 20;     // equivalent-sphere diameter of each grain, in voxels
  double diameter_spread = 0.15;       // +- relative spread of that diameter
  int grains = 0;                      // 0: as many as fit after `attempts` failures
  int attempts = 400;                  // failed placements before giving up
  double touching = 0.4;               // probability that a grain is placed touching another
  bool allow_cut = false;              // grains may cross the image border
  // Shape ranges: radii relative to the largest semi-axis, exponents, octant asymmetry.
  double min_aspect = 0.55, e_min = 0.6, e_max = 1.4, asymmetry = 0.15;
  VoxeliseOptions voxelise;
};

struct SyntheticSpecimen {
  LabelVolume volume;
  std::vector<SyntheticGrain> grains;  // label i+1 is grains[i]
};

// Random shapes and poses placed without overlap (a new grain either at a random place, its
// bounding sphere clear of all others, or touching a placed one at a common support point,
// separated from it by their common support plane), then voxelised. Deterministic in the seed.
SyntheticSpecimen make_specimen(const SpecimenOptions& options);

// The truth as a library (id "label-N", label, pose, source "synthetic"), so that a recovered
// library can be compared with it particle by particle.
library::Library truth_library(const SyntheticSpecimen& s);
SyntheticGrain grain_from_particle(const library::Particle& p);

// How well a recovered particle matches its true grain.
struct RecoveryScore {
  double volume_error = 0;    // (V_fit - V_true) / V_true
  double centre_error = 0;    // |mass centre fit - true| / d_eq(true)
  // Angle between the major second-moment axes, degrees; NaN when the true grain's middle /
  // major axis ratio exceeds 0.9 (the major axis is then ill-defined).
  double axis_error_deg = 0;
  double iou = 0;             // intersection over union of the posed solids (Monte Carlo)
};
RecoveryScore score_recovery(const SyntheticGrain& truth, const library::Particle& fitted, int samples = 20000,
                             unsigned seed = 3);

}  // namespace grains::volume
