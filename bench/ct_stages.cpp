// Where a grain's time goes in `grains ct`: surface, scan checks, fit, scan descriptors,
// fitted-shape descriptors, voxel descriptors, one thread, per voxels-per-diameter.
// Usage: bench_ct_stages [GRAINS_PER_RESOLUTION]   (bench/ct.md "Where the time goes")
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "grains/fit/fit.h"
#include "grains/io/scan.h"
#include "grains/morphology/descriptors.h"
#include "grains/volume/grains.h"
#include "grains/volume/synthetic.h"

using namespace grains;
using namespace grains::volume;
using Clock = std::chrono::steady_clock;

static double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 4;
  std::printf("| vpd | grains | points | surface s | scan checks s | fit s (of which solve) | scan descriptors s | fitted-shape descriptors s | voxel descriptors s |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|\n");
  for (double vpd : {10.0, 20.0, 40.0}) {
    SpecimenOptions o;
    o.dims = {static_cast<std::int64_t>(4 * vpd), static_cast<std::int64_t>(4 * vpd), static_cast<std::int64_t>(4 * vpd)};
    o.voxels_per_diameter = vpd;
    o.grains = n;
    const SyntheticSpecimen sp = make_specimen(o);
    double t_surf = 0, t_scan = 0, t_fit = 0, t_solve = 0, t_ds = 0, t_df = 0, t_dv = 0;
    std::size_t points = 0;
    const auto boxes = label_boxes(sp.volume);
    fit::FitOptions fo;
    fo.max_points = 4000;
    for (const auto& b : boxes) {
      auto t = Clock::now();
      const GrainSurface s = grain_surface(sp.volume, b);
      t_surf += since(t);
      t = Clock::now();
      const io::Scan scan = io::make_scan(s.vertices, s.triangles, "grain");
      t_scan += since(t);
      points += scan.points.size();
      t = Clock::now();
      const fit::FitResult f = fit::fit_scan(scan, fo);
      t_fit += since(t);
      t_solve += f.report.solve_time_s;
      t = Clock::now();
      const morphology::Descriptors ds = morphology::describe_scan(scan);
      t_ds += since(t);
      t = Clock::now();
      (void)morphology::describe_shape(f.shape, 32);
      t_df += since(t);
      t = Clock::now();
      (void)voxel_descriptors(sp.volume, b, s, ds.hull_volume.value_or(0));
      t_dv += since(t);
    }
    const double k = static_cast<double>(boxes.size());
    std::printf("| %.0f | %zu | %.0f | %.3f | %.3f | %.3f (%.3f) | %.3f | %.3f | %.4f |\n", vpd, boxes.size(), points / k,
                t_surf / k, t_scan / k, t_fit / k, t_solve / k, t_ds / k, t_df / k, t_dv / k);
  }
}
