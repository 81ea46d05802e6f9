#include "grains/volume/ct.h"

#include <omp.h>

#include <chrono>
#include <mutex>

#include "grains/io/scan.h"
#include "grains/from_scan/from_scan.h"

namespace grains::volume {

library::Particle ct_particle(const LabelVolume& v, const LabelBox& box, const CtOptions& o) {
  const GrainSurface s = grain_surface(v, box, o.surface);
  const std::string name = v.path + "#" + std::to_string(box.label);
  io::Scan scan = io::make_scan(s.vertices, s.triangles, name);
  library::Particle p = library::particle_from_scan(scan, "label-" + std::to_string(box.label), v.path, o.fit);
  p.label = box.label;
  p.descriptors["voxels"] = voxel_descriptors(v, box, s, p.fit && p.fit->hull_volume ? *p.fit->hull_volume : 0.0);
  p.descriptors["voxels"]["cut_by_border"] = box.cut_by_border;
  if (box.cut_by_border && p.fit)
    p.fit->notes.push_back("cut by the image border: the surface is closed along the border, so the shape is that of "
                           "the part inside the image");
  return p;
}

CtResult ct_library(const LabelVolume& v, const CtOptions& o, const std::function<void(std::size_t, std::size_t)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  o.fit.validate();
  CtResult r;
  const std::vector<LabelBox> boxes = label_boxes(v, o.background);
  r.labels = boxes.size();
  std::vector<const LabelBox*> work;
  for (const auto& b : boxes) {
    if (b.voxels < o.min_voxels) {
      ++r.small;
      r.small_labels.push_back(b.label);
    } else {
      if (b.cut_by_border) {
        ++r.cut;
        r.cut_labels.push_back(b.label);
      }
      if (!b.cut_by_border || o.include_cut) work.push_back(&b);
    }
  }
  std::vector<std::optional<library::Particle>> out(work.size());
  std::vector<std::string> errors(work.size());
  std::mutex mu;
  std::size_t done = 0;
  const int threads = o.threads > 0 ? o.threads : omp_get_max_threads();
  if (progress) progress(0, work.size());
  // Grains differ in size and in how long their fit takes: hand them out one at a time.
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads)
  for (std::size_t i = 0; i < work.size(); ++i) {
    try {
      out[i] = ct_particle(v, *work[i], o);
    } catch (const std::exception& e) {
      errors[i] = e.what();
    }
    std::lock_guard<std::mutex> lock(mu);
    ++done;
    if (progress) progress(done, work.size());
  }
  for (std::size_t i = 0; i < work.size(); ++i) {
    if (out[i]) {
      out[i]->pose.orientation.normalize();
      r.library.particles.push_back(std::move(*out[i]));
    } else {
      r.failures.push_back({work[i]->label, errors[i]});
    }
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace grains::volume
