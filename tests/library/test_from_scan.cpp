// From scan files to library particles: fit + descriptors + volumes.
#include <gtest/gtest.h>

#include <filesystem>

#include "grains/from_scan/from_scan.h"

using namespace grains;
using namespace grains::library;

namespace {
const std::string kScans = std::string(GRAINS_SHARED_DIR) + "/data/scans";
}

TEST(LibraryFromScan, FittedVolumeLiesBetweenMeshAndHull) {
  if (!std::filesystem::exists(kScans)) GTEST_SKIP() << kScans << " missing";
  fit::FitOptions o;
  o.max_points = 3000;
  for (const char* rel : {"ibois_stones_MIT/ibois_stone_AAA_lowres_mesh.ply", "ibois_stones_MIT/ibois_stone_E22_lowres_mesh.ply",
                          "eesd_stones_GPL3/eesd_stone15_scan_closed_mesh.stl"}) {
    SCOPED_TRACE(rel);
    const Particle p = particle_from_scan_file(kScans + "/" + rel, id_from_path(rel), o);
    ASSERT_TRUE(p.fit.has_value());
    ASSERT_TRUE(p.fit->mesh_volume.has_value());
    ASSERT_TRUE(p.fit->hull_volume.has_value());
    EXPECT_LT(*p.fit->mesh_volume, *p.fit->hull_volume);
    EXPECT_GT(p.fit->fitted_volume, *p.fit->mesh_volume);
    EXPECT_LT(p.fit->fitted_volume, *p.fit->hull_volume);
    EXPECT_TRUE(p.descriptors.contains("scan"));
    EXPECT_TRUE(p.descriptors.contains("fitted"));
    EXPECT_EQ(p.source, kScans + "/" + rel);
  }
}
