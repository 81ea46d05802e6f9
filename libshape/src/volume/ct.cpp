#include "grains/volume/ct.h"

#include <omp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>

#include "grains/io/scan.h"
#include "grains/from_scan/from_scan.h"

namespace grains::volume {

namespace {

// Sorts the boxes into the left-out (small, cut) and the grains to fit, in label order.
std::vector<const LabelBox*> select_work(const std::vector<LabelBox>& boxes, const CtOptions& o, CtResult& r) {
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
  return work;
}

void collect(std::vector<std::optional<library::Particle>>& out, const std::vector<std::string>& errors,
             const std::vector<const LabelBox*>& work, CtResult& r) {
  for (std::size_t i = 0; i < work.size(); ++i) {
    if (out[i]) {
      out[i]->pose.orientation.normalize();
      r.library.particles.push_back(std::move(*out[i]));
    } else {
      r.failures.push_back({work[i]->label, errors[i]});
    }
  }
}

}  // namespace

library::Particle ct_particle(const LabelVolume& v, const SliceSource& slice, const LabelBox& box, const CtOptions& o) {
  const GrainSurface s = grain_surface(v, slice, box, o.surface);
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

library::Particle ct_particle(const LabelVolume& v, const LabelBox& box, const CtOptions& o) {
  const std::int64_t n = v.dims[0] * v.dims[1];
  return ct_particle(v, [&](std::int64_t k) { return v.labels.data() + k * n; }, box, o);
}

CtResult ct_library(const LabelVolume& v, const CtOptions& o, const std::function<void(std::size_t, std::size_t)>& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  o.fit.validate();
  CtResult r;
  const std::vector<LabelBox> boxes = label_boxes(v, o.background);
  const std::vector<const LabelBox*> work = select_work(boxes, o, r);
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
  collect(out, errors, work, r);
  r.peak_slices = v.dims[2];
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

CtResult ct_library_streamed(const std::string& path, const ReadOptions& ro, const CtOptions& o,
                             const std::function<void(std::size_t, std::size_t)>& progress, LabelVolume* header) {
  const auto t0 = std::chrono::steady_clock::now();
  o.fit.validate();
  CtResult r;
  using Slice = std::shared_ptr<const std::vector<std::uint32_t>>;

  // Pass 1: boxes and moments, one slice in memory.
  std::unique_ptr<SliceReader> reader = open_volume(path, ro);
  const LabelVolume geo = reader->header();  // labels empty
  if (header) *header = geo;
  const auto& d = geo.dims;
  const std::int64_t n = d[0] * d[1];
  std::vector<LabelBox> boxes;
  {
    LabelBoxScanner scan(d, o.background);
    std::vector<std::uint32_t> slice(static_cast<std::size_t>(n));
    for (std::int64_t k = 0; k < d[2]; ++k) {
      reader->read_slice(slice.data());
      scan.add_slice(k, slice.data());
    }
    boxes = scan.finish();
  }
  reader.reset();
  const std::vector<const LabelBox*> work = select_work(boxes, o, r);

  // Pass 2: each grain needs slices [zlo, zhi] (its padded box inside the image); grains are
  // handed out in order of zhi, so those handed out are a prefix of `order` and the slices
  // below the smallest zlo of the rest (suffix_lo) are needed by no one still to come.
  const int pad = surface_pad(o.surface);
  std::vector<std::int64_t> zlo(work.size()), zhi(work.size());
  for (std::size_t i = 0; i < work.size(); ++i) {
    zlo[i] = std::max<std::int64_t>(0, work[i]->lo[2] - pad);
    zhi[i] = std::min<std::int64_t>(d[2] - 1, work[i]->hi[2] + pad);
  }
  std::vector<std::size_t> order(work.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return zhi[a] < zhi[b]; });
  std::vector<std::int64_t> suffix_lo(order.size() + 1, d[2]);
  for (std::size_t q = order.size(); q-- > 0;) suffix_lo[q] = std::min(suffix_lo[q + 1], zlo[order[q]]);

  std::vector<std::optional<library::Particle>> out(work.size());
  std::vector<std::string> errors(work.size());
  // Slices alive, in the window or only in a worker's hands (a slice is freed with its last holder).
  std::atomic<std::int64_t> live{0};
  std::vector<Slice> window(static_cast<std::size_t>(d[2]));
  std::mutex mu;
  std::condition_variable cv;
  std::size_t done = 0, taken = 0, ready = 0;  // grains finished; handed out (order prefix); whose box is in
  std::int64_t next_z = 0, released = 0;
  bool reading = false;
  std::string read_error;
  const int threads = o.threads > 0 ? o.threads : omp_get_max_threads();
  if (!work.empty()) reader = open_volume(path, ro);
  if (progress) progress(0, work.size());
  // Drops the slices no grain still to be handed out needs (workers hold their own).
  auto release = [&] {
    const std::int64_t keep = suffix_lo[taken];
    for (; released < std::min(keep, next_z); ++released)
      if (window[static_cast<std::size_t>(released)]) {
        window[static_cast<std::size_t>(released)].reset();
      }
  };
  // Every thread works grains whose box is in; when none waits, one of them (never two at once)
  // reads the next slice: the reading never runs ahead of the fits, and a slice is read in
  // milliseconds while a fit takes far longer.
#pragma omp parallel num_threads(threads)
  {
    std::unique_lock<std::mutex> lock(mu);
    while (true) {
      if (!read_error.empty() || done == work.size()) break;
      if (taken < ready) {
        const std::size_t i = order[taken++];
        std::vector<Slice> mine(window.begin() + zlo[i], window.begin() + zhi[i] + 1);
        release();
        lock.unlock();
        const std::int64_t z0 = zlo[i];
        try {
          out[i] = ct_particle(geo, [&](std::int64_t k) { return mine[static_cast<std::size_t>(k - z0)]->data(); },
                               *work[i], o);
        } catch (const std::exception& e) {
          errors[i] = e.what();
        }
        mine.clear();
        lock.lock();
        ++done;
        if (progress) progress(done, work.size());
        cv.notify_all();
        continue;
      }
      if (!reading && next_z < d[2] && ready < work.size()) {
        reading = true;
        const std::int64_t z = next_z;
        lock.unlock();
        std::shared_ptr<std::vector<std::uint32_t>> s;
        std::string err;
        try {
          s.reset(new std::vector<std::uint32_t>(static_cast<std::size_t>(n)), [&live](std::vector<std::uint32_t>* p) {
            delete p;
            --live;
          });
          r.peak_slices = std::max(r.peak_slices, ++live);
          reader->read_slice(s->data());
        } catch (const std::exception& e) {
          err = e.what();
          if (err.empty()) err = "read failed";
        }
        lock.lock();
        reading = false;
        if (!err.empty()) {
          read_error = err;
        } else {
          window[static_cast<std::size_t>(z)] = std::move(s);
          next_z = z + 1;
          while (ready < order.size() && zhi[order[ready]] <= z) ++ready;
          release();
        }
        cv.notify_all();
        continue;
      }
      cv.wait(lock);
    }
    cv.notify_all();
  }
  if (!read_error.empty()) throw VolumeError(read_error);
  collect(out, errors, work, r);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace grains::volume
