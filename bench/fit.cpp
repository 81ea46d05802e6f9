// bench_fit: what fit accuracy (RMS true distance) costs in time, over point count, solver
// tolerance, downsampling (--max-points) and solver, on a synthetic grain and on real scans.
// Writes CSV to argv[1] (default bench/results/fit/fit.csv) and prints a Markdown table.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "grains/fit/fit.h"
#include "grains/fit/sample.h"
#include "grains/io/scan.h"

using namespace grains;

int main(int argc, char** argv) {
  const std::string out_path = argc > 1 ? argv[1] : std::string(GRAINS_SOURCE_DIR) + "/bench/results/fit/fit.csv";
  std::filesystem::create_directories(std::filesystem::path(out_path).parent_path());
  std::ofstream csv(out_path);
  csv << "case,points,solver,tolerance,max_points,time_s,solve_time_s,iterations,rms_relative,max_relative\n";
  std::printf("| case | points | solver | tol | max_points | time s | solve s | it | RMS/r_eq | max/r_eq |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  auto run = [&](const std::string& name, const std::vector<Vec3>& pts, fit::Solver s, double tol, std::size_t maxp) {
    fit::FitOptions o;
    o.solver = s;
    o.tolerance = tol;
    o.max_points = maxp;
    const auto r = fit::fit_points(pts, o).report;
    std::printf("| %s | %zu | %s | %g | %zu | %.3f | %.3f | %d | %.5f | %.5f |\n", name.c_str(), pts.size(),
                fit::to_string(s), tol, maxp, r.time_s, r.solve_time_s, r.iterations, r.rms_relative, r.max_relative);
    csv << name << "," << pts.size() << "," << fit::to_string(s) << "," << tol << "," << maxp << "," << r.time_s << ","
        << r.solve_time_s << "," << r.iterations << "," << r.rms_relative << "," << r.max_relative << "\n";
    std::fflush(stdout);
  };
  const auto shape = PolySuperellipsoid({1.6, 1.1, 0.9, 0.7, 0.5, 0.4}, 0.7, 1.2);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.9, Vec3(0.3, -0.5, 0.8).normalized()));
  for (std::size_t n : {500, 2000, 10000, 50000}) {
    fit::SampleOptions so;
    so.n = n;
    so.noise = 0.01;
    const auto pts = fit::sample_surface(shape, Vec3(10, 20, 30), q, so);
    for (auto s : {fit::Solver::Ceres, fit::Solver::Ipopt})
      for (double tol : {1e-4, 1e-10}) run("synthetic 1% noise", pts, s, tol, 0);
    if (n == 50000)
      for (std::size_t m : {1000, 5000}) run("synthetic 1% noise", pts, fit::Solver::Ceres, 1e-10, m);
  }
  const std::string scans = std::string(GRAINS_SHARED_DIR) + "/data/scans/";
  for (const char* rel : {"ibois_stones_MIT/ibois_stone_AAA_lowres_mesh.ply", "ibois_stones_MIT/ibois_stone_E22_lowres_mesh.ply",
                          "eesd_stones_GPL3/eesd_stone15_scan_closed_mesh.stl"}) {
    if (!std::filesystem::exists(scans + rel)) continue;
    const auto scan = io::read_scan(scans + rel);
    const std::string name = std::filesystem::path(rel).stem().string();
    for (auto s : {fit::Solver::Ceres, fit::Solver::Ipopt}) run(name, scan.points, s, 1e-10, 0);
    run(name, scan.points, fit::Solver::Ceres, 1e-10, 2000);
  }
  return 0;
}
