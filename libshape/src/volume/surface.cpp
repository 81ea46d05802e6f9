#include <vtkDecimatePro.h>
#include <vtkFlyingEdges3D.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkCellArray.h>
#include <vtkIdList.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <map>

#include "grains/fit/fit.h"
#include "grains/volume/grains.h"
#include "image.h"

namespace grains::volume {

LabelBoxScanner::LabelBoxScanner(const std::array<std::int64_t, 3>& dims, std::uint32_t background)
    : dims_(dims), background_(background), last_(background) {}

void LabelBoxScanner::add_slice(std::int64_t k, const std::uint32_t* slice) {
  // Moments are accumulated about the first voxel seen, then shifted to lo (precision far from
  // the origin of a large image).
  const auto& d = dims_;
  for (std::int64_t j = 0; j < d[1]; ++j)
    for (std::int64_t i = 0; i < d[0]; ++i) {
      const std::uint32_t l = slice[static_cast<std::size_t>(i + d[0] * j)];
      if (l == background_) continue;
      std::size_t s;
      if (l == last_) {
        s = last_slot_;
      } else {
        auto [it, fresh] = slot_.try_emplace(l, boxes_.size());
        if (fresh) {
          LabelBox b;
          b.label = l;
          b.lo = {i, j, k};
          b.hi = {i, j, k};
          boxes_.push_back(b);
          ref_.emplace_back(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k));
        }
        s = it->second;
        last_ = l, last_slot_ = s;
      }
      LabelBox& b = boxes_[s];
      const std::int64_t idx[3] = {i, j, k};
      for (int a = 0; a < 3; ++a) b.lo[a] = std::min(b.lo[a], idx[a]), b.hi[a] = std::max(b.hi[a], idx[a]);
      const Vec3 x = Vec3(static_cast<double>(i), static_cast<double>(j), static_cast<double>(k)) - ref_[s];
      ++b.voxels;
      b.first += x;
      b.second += x * x.transpose();
    }
}

std::vector<LabelBox> LabelBoxScanner::finish() {
  const auto& d = dims_;
  for (std::size_t s = 0; s < boxes_.size(); ++s) {
    LabelBox& b = boxes_[s];
    const Vec3 shift = ref_[s] - Vec3(static_cast<double>(b.lo[0]), static_cast<double>(b.lo[1]), static_cast<double>(b.lo[2]));
    // sum (x + t)(x + t)^T = S2 + S1 t^T + t S1^T + n t t^T
    b.second += b.first * shift.transpose() + shift * b.first.transpose() + static_cast<double>(b.voxels) * shift * shift.transpose();
    b.first += static_cast<double>(b.voxels) * shift;
    for (int a = 0; a < 3; ++a) b.cut_by_border = b.cut_by_border || b.lo[a] == 0 || b.hi[a] == d[a] - 1;
  }
  std::vector<LabelBox> out = std::move(boxes_);
  boxes_.clear();
  ref_.clear();
  slot_.clear();
  std::sort(out.begin(), out.end(), [](const LabelBox& a, const LabelBox& b) { return a.label < b.label; });
  return out;
}

std::vector<LabelBox> label_boxes(const LabelVolume& v, std::uint32_t background) {
  LabelBoxScanner scan(v.dims, background);
  const std::int64_t n = v.dims[0] * v.dims[1];
  for (std::int64_t k = 0; k < v.dims[2]; ++k) scan.add_slice(k, v.labels.data() + k * n);
  return scan.finish();
}

int surface_pad(const SurfaceOptions& o) { return 2 + static_cast<int>(std::ceil(3 * std::max(0.0, o.sigma))); }

GrainSurface grain_surface(const LabelVolume& v, const LabelBox& box, const SurfaceOptions& o) {
  const std::int64_t n = v.dims[0] * v.dims[1];
  return grain_surface(v, [&](std::int64_t k) { return v.labels.data() + k * n; }, box, o);
}

GrainSurface grain_surface(const LabelVolume& v, const SliceSource& slice, const LabelBox& box, const SurfaceOptions& o) {
  const int pad = surface_pad(o);
  std::array<std::int64_t, 3> n{}, lo{};
  for (int a = 0; a < 3; ++a) {
    lo[a] = box.lo[a] - pad;
    n[a] = box.hi[a] - box.lo[a] + 1 + 2 * pad;
  }
  // The padded box may leave the image: voxels outside count as not this grain.
  std::vector<float> mask(static_cast<std::size_t>(n[0] * n[1] * n[2]), 0.f);
  for (std::int64_t k = std::max<std::int64_t>(0, lo[2]); k < std::min(v.dims[2], lo[2] + n[2]); ++k) {
    const std::uint32_t* sk = slice(k);
    for (std::int64_t j = std::max<std::int64_t>(0, lo[1]); j < std::min(v.dims[1], lo[1] + n[1]); ++j)
      for (std::int64_t i = std::max<std::int64_t>(0, lo[0]); i < std::min(v.dims[0], lo[0] + n[0]); ++i)
        if (sk[static_cast<std::size_t>(i + v.dims[0] * j)] == box.label)
          mask[static_cast<std::size_t>((i - lo[0]) + n[0] * ((j - lo[1]) + n[1] * (k - lo[2])))] = 1.f;
  }
  detail::gaussian_blur(mask, n, o.sigma);

  vtkNew<vtkImageData> img;
  img->SetDimensions(static_cast<int>(n[0]), static_cast<int>(n[1]), static_cast<int>(n[2]));
  const Vec3 org = v.position(static_cast<double>(lo[0]), static_cast<double>(lo[1]), static_cast<double>(lo[2]));
  img->SetOrigin(org.x(), org.y(), org.z());
  img->SetSpacing(v.spacing.x(), v.spacing.y(), v.spacing.z());
  vtkNew<vtkFloatArray> a;
  a->SetNumberOfComponents(1);
  a->SetArray(mask.data(), static_cast<vtkIdType>(mask.size()), 1);  // 1: VTK does not free it
  img->GetPointData()->SetScalars(a);
  vtkNew<vtkFlyingEdges3D> fe;
  fe->SetInputData(img);
  fe->SetValue(0, 0.5);
  fe->ComputeNormalsOff();
  fe->ComputeGradientsOff();
  fe->ComputeScalarsOff();
  fe->Update();
  vtkPolyData* pd = fe->GetOutput();
  vtkNew<vtkDecimatePro> dec;
  if (o.max_vertices > 0 && static_cast<std::size_t>(pd->GetNumberOfPoints()) > o.max_vertices) {
    dec->SetInputData(pd);
    dec->SetTargetReduction(1.0 - static_cast<double>(o.max_vertices) / static_cast<double>(pd->GetNumberOfPoints()));
    dec->PreserveTopologyOn();  // no holes, no splits: the surface stays closed
    dec->SplittingOff();
    dec->BoundaryVertexDeletionOff();
    dec->Update();
    pd = dec->GetOutput();
  }
  GrainSurface s;
  s.vertices.reserve(static_cast<std::size_t>(pd->GetNumberOfPoints()));
  for (vtkIdType i = 0; i < pd->GetNumberOfPoints(); ++i) {
    double p[3];
    pd->GetPoint(i, p);
    s.vertices.emplace_back(p[0], p[1], p[2]);
  }
  vtkCellArray* polys = pd->GetPolys();
  s.triangles.reserve(static_cast<std::size_t>(polys->GetNumberOfCells()));
  vtkNew<vtkIdList> ids;
  for (polys->InitTraversal(); polys->GetNextCell(ids);)
    if (ids->GetNumberOfIds() == 3)
      s.triangles.push_back({static_cast<int>(ids->GetId(0)), static_cast<int>(ids->GetId(1)), static_cast<int>(ids->GetId(2))});
  if (s.triangles.empty())
    throw VolumeError(v.path + ": label " + std::to_string(box.label) + " (" + std::to_string(box.voxels) +
                      " voxels) has no surface after smoothing (too thin)");
  double vol = fit::mesh_volume(s.vertices, s.triangles);
  if (vol < 0) {
    for (auto& t : s.triangles) std::swap(t[1], t[2]);
    vol = -vol;
  }
  if (o.preserve_volume) {
    std::vector<Vec3> normal(s.vertices.size(), Vec3::Zero());
    double area = 0;
    for (const auto& t : s.triangles) {
      const Vec3 n = (s.vertices[t[1]] - s.vertices[t[0]]).cross(s.vertices[t[2]] - s.vertices[t[0]]);
      area += 0.5 * n.norm();
      for (int c = 0; c < 3; ++c) normal[t[c]] += n;
    }
    const double delta = (static_cast<double>(box.voxels) * v.spacing.prod() - vol) / area;
    for (std::size_t i = 0; i < s.vertices.size(); ++i)
      if (normal[i].squaredNorm() > 0) s.vertices[i] += delta * normal[i].normalized();
  }
  return s;
}

VoxelDescriptors voxel_descriptors(const LabelVolume& v, const LabelBox& b, const GrainSurface& s, double hull_volume) {
  VoxelDescriptors d;
  const double dv = v.spacing.prod();
  const double n = static_cast<double>(b.voxels);
  d.voxels = b.voxels;
  d.volume = n * dv;
  d.equivalent_diameter = std::cbrt(6 * d.volume / M_PI);
  const Vec3 mean = b.first / n;  // index units about lo
  d.centroid = v.position(b.lo[0] + mean.x(), b.lo[1] + mean.y(), b.lo[2] + mean.z());
  // Covariance in physical units, each voxel a uniform cube (its own variance h^2/12 added).
  Mat3 cov = b.second / n - mean * mean.transpose();
  const Mat3 S = v.spacing.asDiagonal();
  cov = S * cov * S;
  for (int a = 0; a < 3; ++a) cov(a, a) += v.spacing[a] * v.spacing[a] / 12;
  Eigen::SelfAdjointEigenSolver<Mat3> es(cov);
  Vec3 ev = es.eigenvalues().cwiseMax(0.0);  // ascending
  Vec3 len(std::sqrt(ev[2]), std::sqrt(ev[1]), std::sqrt(ev[0]));
  const double prod = len.prod();
  if (prod > 0) len *= d.equivalent_diameter / std::cbrt(prod);
  d.L = len[0], d.I = len[1], d.S = len[2];
  d.axes.col(0) = es.eigenvectors().col(2);
  d.axes.col(1) = es.eigenvectors().col(1);
  d.axes.col(2) = d.axes.col(0).cross(d.axes.col(1));
  d.flatness = d.I > 0 ? d.S / d.I : 0;
  d.elongation = d.L > 0 ? d.I / d.L : 0;
  double area = 0;
  for (const auto& t : s.triangles)
    area += 0.5 * (s.vertices[t[1]] - s.vertices[t[0]]).cross(s.vertices[t[2]] - s.vertices[t[0]]).norm();
  d.surface_area = area;
  d.sphericity = area > 0 ? std::cbrt(M_PI) * std::pow(6 * d.volume, 2.0 / 3.0) / area : 0;
  d.hull_volume = hull_volume;
  d.convexity = hull_volume > 0 ? d.volume / hull_volume : 0;
  return d;
}

void to_json(nlohmann::json& j, const VoxelDescriptors& d) {
  j = {{"voxels", d.voxels},
       {"volume", d.volume},
       {"equivalent_diameter", d.equivalent_diameter},
       {"centroid", {d.centroid.x(), d.centroid.y(), d.centroid.z()}},
       {"major_axis_length", d.L},
       {"middle_axis_length", d.I},
       {"minor_axis_length", d.S},
       {"flatness", d.flatness},
       {"elongation", d.elongation},
       {"surface_area", d.surface_area},
       {"true_sphericity", d.sphericity},
       {"hull_volume", d.hull_volume},
       {"convexity", d.convexity}};
}

}  // namespace grains::volume
