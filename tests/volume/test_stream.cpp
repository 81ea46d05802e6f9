// grains ct's streamed path (ct_library_streamed: the file read twice a slice at a time, a
// grain handed out as soon as its padded box is in) against the whole-volume path
// (read_volume + ct_library): the same library (numbers to 1e-12), holding fewer slices than
// the volume has; the slice readers of the other formats stack to the same labels.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "grains/library/library.h"
#include "grains/volume/ct.h"
#include "grains/volume/synthetic.h"

namespace fs = std::filesystem;
using namespace grains;
using namespace grains::volume;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(GRAINS_BINARY_DIR) / "test_scratch" / "volume_stream";
  fs::create_directories(d);
  return d / name;
}

// Where two results differ ("" if nowhere): the same keys, strings and counts, numbers to
// 1e-12 relative. Not bit for bit: the CGAL hull of the same points may triangulate coplanar
// facets differently with the thread's random state (morphology/cgal_geometry.cpp), which
// moves hull volumes and what follows from them in the last bits, in either path alike. The
// fit's clock readings (time_s, solve_time_s) are skipped.
std::string differ(const nlohmann::json& a, const nlohmann::json& b, const std::string& where) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    if (std::abs(x - y) <= 1e-12 * std::max({1.0, std::abs(x), std::abs(y)})) return "";
    return where + ": " + a.dump() + " vs " + b.dump();
  }
  if (a.type() != b.type() || a.size() != b.size()) return where + ": " + a.dump().substr(0, 200) + " vs " + b.dump().substr(0, 200);
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (it.key() == "time_s" || it.key() == "solve_time_s") continue;
      if (!b.contains(it.key())) return where + "." + it.key() + ": missing";
      if (auto d = differ(it.value(), b.at(it.key()), where + "." + it.key()); !d.empty()) return d;
    }
    return "";
  }
  if (a.is_array()) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if (auto d = differ(a[i], b[i], where + "[" + std::to_string(i) + "]"); !d.empty()) return d;
    return "";
  }
  return a == b ? "" : where + ": " + a.dump().substr(0, 200) + " vs " + b.dump().substr(0, 200);
}

// The library and the failures, the volume's path replaced by a placeholder (the library names
// its source file).
nlohmann::json result(const CtResult& r, const std::string& path) {
  std::string s = library::to_json(r.library).dump();
  for (std::size_t p; (p = s.find(path)) != std::string::npos;) s.replace(p, path.size(), "VOLUME");
  nlohmann::json j = nlohmann::json::parse(s);
  for (const auto& f : r.failures) j["failures"].push_back({f.label, f.message});
  return j;
}

}  // namespace

TEST(CtStreamed, SameLibraryAsWholeVolume) {
  SpecimenOptions so;
  so.dims = {32, 32, 140};
  so.voxels_per_diameter = 12;
  so.grains = 4;
  so.touching = 0.5;
  so.allow_cut = true;  // grains at z = 0 and nz - 1 clip their padded boxes
  so.voxelise.seed = 4;
  const SyntheticSpecimen sp = make_specimen(so);
  ASSERT_GE(sp.grains.size(), 3u);
  CtOptions co;
  co.threads = 2;
  co.include_cut = true;
  co.fit.starts = 1;
  co.fit.max_points = 300;  // a stride subsample: a quicker fit, the same in both paths

  const fs::path raw = scratch("s.raw"), tif = scratch("s.tif"), nrrd = scratch("s.nrrd");
  WriteOptions w;
  write_volume(sp.volume, raw.string(), VolumeFormat::Raw, w);
  write_volume(sp.volume, tif.string(), VolumeFormat::Tiff, w);
  w.gzip = true;
  write_volume(sp.volume, nrrd.string(), VolumeFormat::Nrrd, w);

  const CtResult whole = ct_library(read_volume(raw.string()), co);
  ASSERT_GE(whole.library.particles.size(), 3u);
  const nlohmann::json expect = result(whole, raw.string());

  LabelVolume header;
  const CtResult s = ct_library_streamed(raw.string(), {}, co, {}, &header);
  EXPECT_EQ(header.dims, sp.volume.dims);
  EXPECT_TRUE(header.labels.empty());
  EXPECT_EQ(differ(result(s, raw.string()), expect, "raw"), "");
  EXPECT_EQ(s.labels, whole.labels);
  EXPECT_EQ(s.cut_labels, whole.cut_labels);
  EXPECT_EQ(s.small_labels, whole.small_labels);
  // Bounded: the window never held the whole volume (grains are about 22 padded slices tall).
  EXPECT_GT(s.peak_slices, 0);
  EXPECT_LT(s.peak_slices, sp.volume.dims[2] * 2 / 3);
  RecordProperty("peak_slices", std::to_string(s.peak_slices));

  // TIFF pages and gzip NRRD, read a slice at a time, stack to the specimen; streamed (every
  // label left out as small, so no fit), the first pass finds the same labels.
  co.threads = 1;
  co.min_voxels = 1 << 30;
  for (const fs::path& f : {tif, nrrd}) {
    SCOPED_TRACE(f.string());
    EXPECT_EQ(read_volume(f.string()).labels, sp.volume.labels);
    const CtResult g = ct_library_streamed(f.string(), {}, co);
    EXPECT_EQ(g.labels, whole.labels);
    EXPECT_EQ(g.small, whole.labels);
    EXPECT_TRUE(g.library.particles.empty());
  }

  // A damaged file fails in the first pass, before any fit, with the reader's message.
  fs::resize_file(raw, fs::file_size(raw) - 100);
  try {
    ct_library_streamed(raw.string(), {}, co);
    FAIL() << "a truncated volume was accepted";
  } catch (const VolumeError& e) {
    EXPECT_NE(std::string(e.what()).find("s.raw: truncated"), std::string::npos) << e.what();
  }
}
