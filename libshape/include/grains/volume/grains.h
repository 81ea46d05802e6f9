// The grains of a labelled volume: one pass for each label's bounding box and voxel moments,
// then per grain (inside its own box only, so memory is bounded by the largest grain) a
// sub-voxel surface and the voxel-based descriptors of the Sand Atlas. Definitions: docs/ct.md.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

#include <nlohmann/json.hpp>

#include "grains/volume/volume.h"

namespace grains::volume {

struct LabelBox {
  std::uint32_t label = 0;
  std::int64_t voxels = 0;
  std::array<std::int64_t, 3> lo{0, 0, 0}, hi{0, 0, 0};  // inclusive voxel index bounds
  bool cut_by_border = false;  // touches the first or last voxel layer along some axis
  // Voxel-centre moments about the box's lo corner (index units), for the descriptors.
  Vec3 first = Vec3::Zero();
  Mat3 second = Mat3::Zero();
};

// Every label other than `background`, sorted by label.
std::vector<LabelBox> label_boxes(const LabelVolume& v, std::uint32_t background = 0);

// label_boxes fed one z slice at a time, for a volume not held whole: the same boxes.
class LabelBoxScanner {
 public:
  LabelBoxScanner(const std::array<std::int64_t, 3>& dims, std::uint32_t background);
  // Slice k (nx * ny labels, x fastest); slices come in order k = 0, 1, ..., nz - 1.
  void add_slice(std::int64_t k, const std::uint32_t* slice);
  std::vector<LabelBox> finish();

 private:
  std::array<std::int64_t, 3> dims_;
  std::uint32_t background_, last_;
  std::size_t last_slot_ = 0;
  // Labels are usually dense (1..N) but need not be: a map from label to slot keeps memory at
  // the number of grains.
  std::map<std::uint32_t, std::size_t> slot_;
  std::vector<LabelBox> boxes_;
  std::vector<Vec3> ref_;
};

struct SurfaceOptions {
  // Gaussian smoothing of the grain's 0/1 mask before the 1/2 isosurface, in voxels: what
  // turns the staircase into a sub-voxel surface (the Sand Atlas' area uses 0.75 too).
  double sigma = 0.75;
  // Smoothing shrinks convex grains (by about sigma^2 times the mean curvature): move the
  // vertices along their normals by the one distance that gives the surface the voxel-count
  // volume, the unbiased volume of a segmentation.
  bool preserve_volume = true;
  // Above this many vertices the surface is decimated (VTK's vtkDecimatePro, topology kept)
  // before the volume offset: at high resolution the fit and the descriptors cost grows with
  // the vertices while the accuracy no longer does. 0: never.
  std::size_t max_vertices = 5000;
};

// Voxels the surface reads around a grain's box on every side (the smoothing's reach and the
// contour's margin): the padded box is what a grain needs of the volume.
int surface_pad(const SurfaceOptions& options);

// The labels of z slice k (nx * ny, x fastest), for a volume not held whole.
using SliceSource = std::function<const std::uint32_t*(std::int64_t k)>;

struct GrainSurface {
  std::vector<Vec3> vertices;  // physical (specimen-frame) coordinates
  std::vector<std::array<int, 3>> triangles;
};

// The surface of one grain: its mask in its box (padded by the smoothing's reach), blurred,
// contoured at 1/2 by VTK's flying edges, decimated above max_vertices, wound outward, then
// (preserve_volume) offset to the voxel volume. Throws VolumeError if it is empty.
GrainSurface grain_surface(const LabelVolume& v, const LabelBox& box, const SurfaceOptions& options = {});
// The same from `geometry` (dims, spacing, origin, path; its labels unused) and the slices of
// the padded box (k from max(0, lo - pad) to min(nz - 1, hi + pad)) handed by `slice`.
GrainSurface grain_surface(const LabelVolume& geometry, const SliceSource& slice, const LabelBox& box,
                           const SurfaceOptions& options = {});

// Voxel-based descriptors with the Sand Atlas' definitions (checked against its tables):
// volume = voxel count x voxel volume; equivalent diameter (6V/pi)^(1/3); inertia-ellipsoid
// axis lengths L >= I >= S proportional to the square roots of the voxel covariance's
// eigenvalues and scaled so that L I S = d_eq^3 (an ellipsoid of the grain's volume and
// second-moment ratios); flatness S/I, elongation I/L; true sphericity
// pi^(1/3) (6V)^(2/3) / A with A the smoothed surface's area; convexity V / (volume of the
// convex hull of that surface).
struct VoxelDescriptors {
  std::int64_t voxels = 0;
  double volume = 0, equivalent_diameter = 0;
  Vec3 centroid = Vec3::Zero();   // physical
  double L = 0, I = 0, S = 0;
  Mat3 axes = Mat3::Identity();   // columns: directions of L, I, S
  double flatness = 0, elongation = 0;
  double surface_area = 0, sphericity = 0;
  double hull_volume = 0, convexity = 0;
};
// `hull_volume` is the convex hull volume of the surface (the caller has it from the scan
// descriptors); 0 leaves convexity 0.
VoxelDescriptors voxel_descriptors(const LabelVolume& v, const LabelBox& box, const GrainSurface& surface,
                                   double hull_volume);
void to_json(nlohmann::json& j, const VoxelDescriptors& d);

}  // namespace grains::volume
