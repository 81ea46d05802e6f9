// Quasi-Monte-Carlo mass properties: error against sample count against time, beside the
// closed form. For a few shapes (the reference poly-superellipsoid, a blocky and a sharp
// superellipsoid) and N = 2^8 .. 2^max per replicate, 16 scrambled replicates each:
// relative error of the pooled volume, mass centre and inertia against the closed form,
// the estimated standard error, and the time per replicate. The closed form's own time is
// printed for comparison.
//
//   build/bin/bench_mass_qmc [max_log2_samples=20] [csv_out]
// Plot: gnuplot -e "csv='bench/results/shape/mass_qmc.csv'; out='bench/results/shape/mass_qmc.png'" bench/mass_qmc.gp
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "grains/shape/mass_properties.h"
#include "grains/shape/quasi_monte_carlo.h"

using namespace grains;

int main(int argc, char** argv) {
  const int max_log2 = argc > 1 ? std::atoi(argv[1]) : 20;
  const std::string csv = argc > 2 ? argv[2] : "";
  struct Case {
    const char* name;
    PolySuperellipsoid shape;
  };
  const Case cases[] = {
      {"reference", PolySuperellipsoid({1.0, 0.5, 0.5, 2.5, 0.5, 1.7}, 0.6, 1.4)},
      {"blocky", PolySuperellipsoid({1.0, 0.6, 0.8, 0.8, 0.4, 0.5}, 0.2, 0.3)},
      {"sharp", PolySuperellipsoid({1.0, 0.6, 0.8, 0.8, 0.4, 0.5}, 1.8, 1.7)},
  };
  std::ofstream out;
  if (!csv.empty()) {
    out.open(csv);
    out << "shape,log2_samples,samples,replicates,seconds_per_replicate,rel_err_volume,rel_se_volume,"
           "rel_err_centre,rel_err_inertia,rel_err_products,closed_form_seconds\n";
  }
  constexpr int replicates = 16;
  for (const auto& c : cases) {
    // Closed form, timed over many calls (it takes microseconds).
    MassProperties exact;
    const int reps = 20000;
    const auto t0 = std::chrono::steady_clock::now();
    double sink = 0;
    for (int i = 0; i < reps; ++i) {
      exact = mass_properties(c.shape, 1.0 + 1e-9 * i);
      sink += exact.volume;
    }
    const double t_exact = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / reps;
    exact = mass_properties(c.shape);
    std::printf("\n%s  (closed form: %.3g us per call, checksum %.6g)\n", c.name, 1e6 * t_exact, sink);
    std::printf("%8s %10s %12s %12s %12s %12s %12s\n", "log2 N", "s/replic.", "err V", "stderr V", "err centre",
                "err I diag", "err I prod");
    const double iscale = exact.inertia.diagonal().maxCoeff(), lscale = c.shape.max_radius();
    for (int k = 8; k <= max_log2; k += 2) {
      QmcOptions opt;
      opt.samples = std::uint64_t{1} << k;
      opt.replicates = replicates;
      opt.seed = 1000 + k;
      const auto t1 = std::chrono::steady_clock::now();
      const auto q = qmc_mass_properties(c.shape, opt);
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count() / replicates;
      const double ev = std::abs(q.properties.volume - exact.volume) / exact.volume;
      const double sev = q.volume_error / exact.volume;
      const double ec = (q.properties.mass_centre - exact.mass_centre).cwiseAbs().maxCoeff() / lscale;
      double ed = 0, ep = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          const double e = std::abs(q.properties.inertia(i, j) - exact.inertia(i, j)) / iscale;
          (i == j ? ed : ep) = std::max(i == j ? ed : ep, e);
        }
      std::printf("%8d %10.3g %12.3e %12.3e %12.3e %12.3e %12.3e\n", k, t, ev, sev, ec, ed, ep);
      if (out)
        out << c.name << ',' << k << ',' << opt.samples << ',' << replicates << ',' << t << ',' << ev << ',' << sev
            << ',' << ec << ',' << ed << ',' << ep << ',' << t_exact << '\n';
    }
  }
  return 0;
}
