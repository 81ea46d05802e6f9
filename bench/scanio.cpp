// bench_scanio [OUT_DIR]: time to read each real scan (read_scan: parse + checks + repair)
// and to describe it (describe_scan: hull, box, integrals), median of repeated runs; and the
// cost and area accuracy of describe_shape against its mesh resolution. Prints a Markdown
// table; with OUT_DIR writes read_times.csv and shape_resolution.csv there.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "grains/io/scan.h"
#include "grains/morphology/descriptors.h"

using namespace grains;
namespace fs = std::filesystem;

namespace {

template <class F>
double median_seconds(int reps, F&& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out_dir = argc > 1 ? argv[1] : "";
  const std::string scans = std::string(GRAINS_SHARED_DIR) + "/data/scans";
  const auto files = io::expand_inputs({scans + "/ibois_stones_MIT", scans + "/eesd_stones_GPL3", scans + "/geotaichi_GPL3"});
  std::FILE* csv = out_dir.empty() ? nullptr : std::fopen((out_dir + "/read_times.csv").c_str(), "w");
  if (csv) std::fprintf(csv, "file,format,bytes,points,triangles,closed,read_ms,describe_ms\n");
  std::printf("| file | format | size (kB) | points used | triangles | closed | read (ms) | describe (ms) |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (const auto& f : files) {
    io::Scan s;
    const double tr = median_seconds(7, [&] { s = io::read_scan(f); });
    morphology::Descriptors d;
    const double td = median_seconds(5, [&] { d = morphology::describe_scan(s); });
    const std::string name = fs::path(f).filename().string();
    const double kb = static_cast<double>(fs::file_size(f)) / 1024.0;
    std::printf("| %s | %s | %.0f | %zu | %zu | %s | %.1f | %.1f |\n", name.c_str(), io::to_string(s.format), kb,
                s.points.size(), s.triangles.size(), s.closed ? "yes" : "no", 1e3 * tr, 1e3 * td);
    if (csv)
      std::fprintf(csv, "%s,%s,%llu,%zu,%zu,%d,%.3f,%.3f\n", name.c_str(), io::to_string(s.format),
                   static_cast<unsigned long long>(fs::file_size(f)), s.points.size(), s.triangles.size(),
                   s.closed ? 1 : 0, 1e3 * tr, 1e3 * td);
  }
  if (csv) std::fclose(csv);

  // describe_shape: area error (sphere, exact 4 pi r^2) and time against the resolution.
  std::FILE* sc = out_dir.empty() ? nullptr : std::fopen((out_dir + "/shape_resolution.csv").c_str(), "w");
  if (sc) std::fprintf(sc, "shape,resolution,triangles,area,area_rel_error,describe_ms\n");
  std::printf("\n| shape | resolution | triangles | surface area | rel. error | describe_shape (ms) |\n");
  std::printf("|---|---|---|---|---|---|\n");
  const struct {
    const char* name;
    PolySuperellipsoid shape;
    double exact;  // 0 = unknown: reference is the finest resolution
  } shapes[] = {{"sphere r=1", PolySuperellipsoid::sphere(1.0), 4 * M_PI},
                {"e1=e2=0.1 rounded cube", PolySuperellipsoid::superellipsoid(1, 1, 1, 0.1, 0.1), 0},
                {"poly-superellipsoid (1,.5,.5,2.5,.5,1.7; .6,1.4)",
                 PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4), 0}};
  for (const auto& sh : shapes) {
    const double ref = sh.exact > 0 ? sh.exact : *morphology::describe_shape(sh.shape, 512).surface_area;
    for (int n : {16, 32, 64, 128}) {
      morphology::Descriptors d;
      const double t = median_seconds(3, [&] { d = morphology::describe_shape(sh.shape, n); });
      const double err = std::abs(*d.surface_area - ref) / ref;
      std::printf("| %s | %d | %zu | %.8g | %.1e | %.1f |\n", sh.name, n, d.triangles, *d.surface_area, err, 1e3 * t);
      if (sc) std::fprintf(sc, "\"%s\",%d,%zu,%.12g,%.3e,%.3f\n", sh.name, n, d.triangles, *d.surface_area, err, 1e3 * t);
    }
  }
  if (sc) std::fclose(sc);
  return 0;
}
