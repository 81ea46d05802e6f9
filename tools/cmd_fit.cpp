// grains fit INPUT... -o LIBRARY.json: fit a poly-superellipsoid to every scan, in parallel,
// and write the successes as one particle library. Each failure is reported and the others
// go on; the exit code says whether some (3) or all (2) failed.
#include <atomic>
#include <iostream>
#include <map>
#include <mutex>
#include <thread>

#include "commands.h"
#include "grains/demio/progress.h"
#include "grains/io/scan.h"
#include "grains/from_scan/from_scan.h"
#include "grains/library/library.h"
#include "grains/shape/output_file.h"
#include "grains/shape/validate.h"

namespace grains::cli {
namespace {

struct FitArgs {
  std::vector<std::string> inputs;
  std::string output;
  std::string solver = "ceres", objective = "radial", loss = "none";
  double loss_scale = 0.02, e_min = 0.1, e_max = 1.9, tolerance = 1e-10;
  double max_points = 0;  // a double, so that -5 reaches the range check instead of wrapping
  int threads = 0, max_iterations = 200, starts = 3;
  bool quiet = false;
};

void run(const FitArgs& a) {
  fit::FitOptions opt;
  try {
    opt.solver = fit::parse_solver(a.solver);
    opt.objective = fit::parse_objective(a.objective);
    opt.loss = fit::parse_loss(a.loss);
    // A fitted exponent outside the supported range would give a library that the reader
    // refuses: the bounds must lie inside it.
    opt.e_min = validate::number_in(a.e_min, validate::kExponent, "--e-min");
    opt.e_max = validate::number_in(a.e_max, validate::kExponent, "--e-max");
    opt.tolerance = a.tolerance;
    opt.loss_scale = validate::number_in(a.loss_scale, {1e-6, 1e6}, "--loss-scale");
    opt.max_points = validate::count(a.max_points, 0, std::uint64_t{1} << 53, "--max-points");
    opt.max_iterations = a.max_iterations;
    opt.starts = a.starts;
    opt.validate();
  } catch (const fit::FitError& e) {
    throw Exit(BadInput, e.what());
  }
  std::vector<std::string> files;
  try {
    files = io::expand_inputs(a.inputs);
  } catch (const io::ScanError& e) {
    throw Exit(BadInput, e.what());
  }
  if (files.empty()) throw Exit(BadInput, "no input files");
  check_output_not_input(a.output, files);

  // Ids from file names, made unique in input order ("stone", "stone-2", ...).
  std::vector<std::string> ids(files.size());
  std::map<std::string, int> seen;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string stem = library::id_from_path(files[i]);
    const int k = ++seen[stem];
    ids[i] = k == 1 ? stem : stem + "-" + std::to_string(k);
  }

  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const unsigned n_threads =
      std::min<unsigned>(a.threads > 0 ? static_cast<unsigned>(a.threads) : hw, static_cast<unsigned>(files.size()));
  std::vector<std::optional<library::Particle>> results(files.size());
  std::vector<std::string> errors(files.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mu;
  dem::ProgressBar::Options po;
  po.label = "fit";
  po.unit = "grains";
  po.terminal = a.quiet ? 0 : -1;
  dem::ProgressBar bar(files.size(), po);
  auto worker = [&] {
    for (std::size_t i; (i = next++) < files.size();) {
      try {
        results[i] = library::particle_from_scan_file(files[i], ids[i], opt);
      } catch (const std::exception& e) {
        // ScanError and FitError already name the file; anything else gets it added.
        const std::string msg = e.what();
        errors[i] = msg.find(files[i]) == std::string::npos ? files[i] + ": " + msg : msg;
      }
      const std::size_t d = ++done;
      std::lock_guard<std::mutex> lock(mu);
      bar.update(d);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < n_threads; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  bar.finish();

  library::Library lib;
  lib.info = {{"generator", "grains fit"},
              {"solver", a.solver},
              {"objective", a.objective},
              {"loss", a.loss},
              {"e_bounds", {a.e_min, a.e_max}}};
  std::size_t failed = 0;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (!results[i]) {
      ++failed;
      std::cerr << "grains fit: " << errors[i] << "\n";
      continue;
    }
    const auto& p = *results[i];
    const auto& r = *p.fit;
    std::cout << p.id << ": rms " << r.rms_distance << " (" << 100 * r.rms_relative << " % of r_eq), max "
              << r.max_distance << " (" << 100 * r.max_relative << " %), e " << p.shape.e1() << " " << p.shape.e2()
              << ", " << r.iterations << " it, " << r.time_s << " s" << (r.converged ? "" : ", NOT CONVERGED")
              << (r.orientation_ill_posed ? ", orientation ill-posed" : "") << "\n";
    lib.particles.push_back(p);
  }
  if (failed == files.size())
    throw Exit(BadInput, "all " + std::to_string(files.size()) + " inputs failed; " + a.output + " not written");
  try {
    library::write_library(lib, a.output);
  } catch (const library::LibraryError& e) {
    throw Exit(Failure, e.what());
  }
  std::cout << "wrote " << a.output << ": " << lib.particles.size() << " particles";
  if (failed) std::cout << ", " << failed << " of " << files.size() << " inputs failed";
  std::cout << "\n";
  if (failed) throw Exit(PartialFailure, std::to_string(failed) + " of " + std::to_string(files.size()) + " inputs failed");
}

void setup(CLI::App& sub) {
  auto a = std::make_shared<FitArgs>();
  sub.add_option("inputs", a->inputs, "scan files, directories or globs (PLY, PCD, STL, OBJ, OFF, XYZ/CSV)")
      ->required();
  sub.add_option("-o,--output", a->output, "particle library to write (JSON)")->required();
  sub.add_option("--solver", a->solver, "ceres (default) or ipopt")->check(CLI::IsMember({"ceres", "ipopt"}));
  sub.add_option("--objective", a->objective, "radial (default: radial distance) or inside-outside (paper eq. 8)")
      ->check(CLI::IsMember({"radial", "inside-outside"}));
  sub.add_option("--loss", a->loss, "robust loss: none (default), huber or cauchy")
      ->check(CLI::IsMember({"none", "huber", "cauchy"}));
  sub.add_option("--loss-scale", a->loss_scale, "robust-loss scale relative to the grain size (default 0.02)");
  sub.add_option("--e-min", a->e_min, "lower bound of e1, e2 (default 0.1)");
  sub.add_option("--e-max", a->e_max, "upper bound of e1, e2 (default 1.9)");
  sub.add_option("--tolerance", a->tolerance, "solver's relative cost tolerance (default 1e-10)");
  sub.add_option("--max-iterations", a->max_iterations, "iterations of the final solve (default 200)");
  sub.add_option("--max-points", a->max_points, "solve on at most this many points (0: all; the report uses all)");
  sub.add_option("--starts", a->starts, "axis assignments tried, 1..3 (default 3)");
  sub.add_option("--threads", a->threads, "grains fitted in parallel (default: all cores)")
      ->check(CLI::Range(0, 4096));
  sub.add_flag("-q,--quiet", a->quiet, "no progress bar (final line only)");
  sub.callback([a] { run(*a); });
}

const Registrar reg("fit", "fit poly-superellipsoids to scans and write a particle library", setup);

}  // namespace
}  // namespace grains::cli
