// Contact detection bench: the seed's section 5.3.3 protocol at full size (10^4 pairs per
// group) for each method and a sweep of tolerances, cold and warm-started.
//   bench_contact [OUT_DIR] [PAIRS_PER_GROUP] [all|prefilter]
// Writes OUT_DIR/summary.csv (one row per group x config x start), OUT_DIR/cdf_*.csv
// (error CDFs, Fig. 16), OUT_DIR/iterations.csv and OUT_DIR/calls.csv (Fig. 17),
// OUT_DIR/separated.csv (exclusion after k iterations, Fig. 15), OUT_DIR/prefilter.csv
// (rejection rates and costs of the bounding prefilter, old against exact) and prints a
// Markdown table. "prefilter" runs only the separated-pair and prefilter parts (and
// leaves the other CSVs alone).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "grains/contact/contact.h"
#include "grains/contact/validation.h"
#include "grains/shape/bounds.h"

using namespace grains;
using namespace grains::contact;
using validation::Group;

namespace {

struct Config {
  std::string name;
  Options opt;
};

std::vector<Config> configs() {
  std::vector<Config> c;
  auto make = [](Options::Algorithm a, double l, double m, double cc) {
    Options o;
    o.algorithm = a;
    o.eps_l = l, o.eps_m = m, o.eps_c = cc;
    return o;
  };
  using A = Options::Algorithm;
  c.push_back({"hybrid", make(A::Hybrid, 1e-6, 1e-6, 1e-6)});
  c.push_back({"lm", make(A::LM, 1e-6, 1e-6, 1e-6)});
  c.push_back({"gjk", make(A::GJK, 1e-6, 1e-6, 1e-6)});
  {
    Options o = make(A::Hybrid, 1e-6, 1e-6, 1e-6);
    o.cold_multistart = false;  // the seed's single cold start (before 14 Dec 2026)
    c.push_back({"hybrid-single-start", o});
  }
  c.push_back({"hybrid-seed-tol", make(A::Hybrid, 0.05, 1e-5, 1e-3)});
  c.push_back({"hybrid-1e-3", make(A::Hybrid, 1e-3, 1e-3, 1e-3)});
  c.push_back({"hybrid-1e-4", make(A::Hybrid, 1e-4, 1e-4, 1e-4)});
  c.push_back({"hybrid-1e-8", make(A::Hybrid, 1e-8, 1e-8, 1e-8)});
  // eps_t (the common-normal test against the pair's size): 0 is the seed's test alone.
  for (double t : {0.0, 1e-4, 1e-2}) {
    Options o = make(A::Hybrid, 1e-6, 1e-6, 1e-6);
    o.eps_t = t;
    c.push_back({t == 0 ? "hybrid-eps_t-0" : t == 1e-4 ? "hybrid-eps_t-1e-4" : "hybrid-eps_t-1e-2", o});
  }
  c.push_back({"gjk-1e-3", make(A::GJK, 1e-3, 1e-3, 1e-3)});
  c.push_back({"gjk-1e-9", make(A::GJK, 1e-9, 1e-9, 1e-9)});
  return c;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, std::size_t(q * double(v.size())))];
}

struct Row {
  std::string group, config, start;
  double p50_pt, p95_pt, p999_pt, max_pt, p50_d, p95_d, p999_d, max_d;
  double frac_pt_1e3, frac_d_1e3;
  double frac_pt_1e3_true, frac_d_1e3_true;  // excluding pairs where a shallower solution was found
  double mean_iter, mean_calls, p50_calls, p95_calls;
  double ns;
  int missed, nan, not_converged, shallower;
};

// Process CPU time, not wall time: the bench machine is shared, and a wall clock would
// charge this process for its neighbours' work.
double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Perturbed {
  PosedShape a, b;
};

// The former prefilter, for comparison: the O(1) radii and no box (a box that never rejects).
Bound old_bound(const PosedShape& p) {
  Bound b;
  b.radius = cheap_bounding_radius(p);
  b.box_half = Vec3::Constant(1e300);
  return b;
}

// The exact WORLD AABBs from the support function (six support calls per pose): the test a
// broad phase holding them could add; measured here to show what collide() leaves out.
bool world_aabbs_disjoint(const PosedShape& a, const PosedShape& b) {
  const Vec3 rel = b.position - a.position;
  for (int i = 0; i < 3; ++i) {
    const Vec3 e = Vec3::Unit(i);
    if (b.support_local(-e)[i] + rel[i] > a.support_local(e)[i]) return true;
    if (b.support_local(e)[i] + rel[i] < a.support_local(-e)[i]) return true;
  }
  return false;
}

// World AABBs of the posed exact boxes (|R| times the half-extents): the cheap world-AABB
// test the shape-frame box allows; the separating-axis test on the posed boxes dominates it.
bool box_world_aabbs_disjoint(const PosedShape& a, const PosedShape& b, const Bound& ba, const Bound& bb) {
  const Vec3 ca = a.rotation * ba.box_centre, cb = (b.position - a.position) + b.rotation * bb.box_centre;
  const Vec3 ha = a.rotation.cwiseAbs() * ba.box_half, hb = b.rotation.cwiseAbs() * bb.box_half;
  return ((cb - ca).cwiseAbs() - ha - hb).maxCoeff() > 0;
}

struct PrefilterRow {
  std::string group, set;
  int pairs = 0, apart = 0;  // apart: the full detector's verdict (not touching)
  int old_rej = 0, sphere_rej = 0, new_rej = 0, waabb_rej = 0, new_or_waabb_rej = 0, box_aabb_rej = 0;
  double ns_old = 0, ns_new = 0;             // prefilter alone, per pair
  double ns_collide_old = 0, ns_collide_new = 0;  // whole collide() per pair (cached bounds)
  int missed = 0;  // constructed contacts the new prefilter rejected (must be 0)
};

// Rejection rates of each prefilter on the pairs (a, b) and the CPU time of collide() with
// the old and the exact bounds (the same detector otherwise: its length scale does not
// depend on the bounds). contacts: pairs known to touch (none may be rejected).
PrefilterRow measure_prefilter(const std::string& group, const std::string& set, const std::vector<PosedShape>& as,
                               const std::vector<PosedShape>& bs, const std::vector<Bound>& ba,
                               const std::vector<Bound>& bb, bool contacts) {
  PrefilterRow row{group, set};
  const std::size_t n = as.size();
  row.pairs = int(n);
  std::vector<Bound> oa(n), ob(n);
  for (std::size_t i = 0; i < n; ++i) oa[i] = old_bound(as[i]), ob[i] = old_bound(bs[i]);
  for (std::size_t i = 0; i < n; ++i) {
    const bool old_r = prefilter_rejects(as[i], bs[i], oa[i], ob[i]);
    const bool sph = (bs[i].position - as[i].position).norm() > ba[i].radius + bb[i].radius;
    const bool nr = prefilter_rejects(as[i], bs[i], ba[i], bb[i]);
    const bool wr = world_aabbs_disjoint(as[i], bs[i]);
    row.box_aabb_rej += box_world_aabbs_disjoint(as[i], bs[i], ba[i], bb[i]);
    row.old_rej += old_r, row.sphere_rej += sph, row.new_rej += nr, row.waabb_rej += wr, row.new_or_waabb_rej += nr || wr;
    if (contacts && nr) ++row.missed;
    row.apart += !collide(as[i], bs[i], Options{}, nullptr, &ba[i], &bb[i]).touching;
  }
  auto time_it = [&](auto&& f) {
    double best = INFINITY;
    for (int rep = 0; rep < 3; ++rep) {
      const double t0 = cpu_seconds();
      f();
      best = std::min(best, (cpu_seconds() - t0) * 1e9 / double(n));
    }
    return best;
  };
  volatile int sink = 0;
  row.ns_old = time_it([&] {  // what the old collide() did per call: O(1) radii, one distance
    int k = 0;
    for (std::size_t i = 0; i < n; ++i)
      k += (bs[i].position - as[i].position).norm() > cheap_bounding_radius(as[i]) + cheap_bounding_radius(bs[i]);
    sink = sink + k;
  });
  row.ns_new = time_it([&] {
    int k = 0;
    for (std::size_t i = 0; i < n; ++i) k += prefilter_rejects(as[i], bs[i], ba[i], bb[i]);
    sink = sink + k;
  });
  double dsink = 0;
  row.ns_collide_old = time_it([&] {
    for (std::size_t i = 0; i < n; ++i) dsink += collide(as[i], bs[i], Options{}, nullptr, &oa[i], &ob[i]).depth;
  });
  row.ns_collide_new = time_it([&] {
    for (std::size_t i = 0; i < n; ++i) dsink += collide(as[i], bs[i], Options{}, nullptr, &ba[i], &bb[i]).depth;
  });
  if (!std::isfinite(dsink)) std::printf("non-finite depth sum\n");
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "bench/results/contact";
  const int n = argc > 2 ? std::atoi(argv[2]) : 10000;
  const bool full = !(argc > 3 && std::string(argv[3]) == "prefilter");
  std::filesystem::create_directories(out);
  set_log_nonconvergence(false);
  const Group groups[3] = {Group::PolySuperellipsoid, Group::Superellipsoid, Group::Ellipsoid};
  std::vector<Row> rows;
  std::vector<PrefilterRow> prows;
  std::ofstream iters, calls_csv, sep(out / "separated.csv"), bcost(out / "bounds_cost.csv");
  if (full) {
    iters.open(out / "iterations.csv");
    calls_csv.open(out / "calls.csv");
    iters << "group,config,iterations,fraction\n";
    calls_csv << "group,config,support_calls,cdf\n";
  }
  sep << "group,prefilter_fraction,iterations,fraction_of_remaining,cumulative\n";
  bcost << "group,shapes,us_per_shape,support_calls_per_shape,exact_over_old_radius_mean,exact_over_old_radius_min\n";

  for (Group g : groups) {
    const std::string gname = validation::to_string(g);
    const auto cases = validation::random_cases(g, n, 0.0, 0.01, 1000 + int(g));
    // The exact bounds, once per shape (here every pair has its own shapes), outside the timing.
    std::vector<Bound> bound_a, bound_b;
    for (const auto& k : cases) bound_a.push_back(bound(k.a())), bound_b.push_back(bound(k.b()));
    {
      // Cost of one exact bound (radius by branch and bound + box): CPU time and support calls.
      const int m = std::min<int>(200, int(cases.size()));
      double ratio_sum = 0, ratio_min = INFINITY, calls = 0;
      const double t0 = cpu_seconds();
      for (int i = 0; i < m; ++i) (void)bound(cases[i].a());
      const double us = (cpu_seconds() - t0) * 1e6 / m;
      for (int i = 0; i < m; ++i) {
        const PosedShape a = cases[i].a();
        calls += double(bounding_radius_bounds(*a.shape, a.mass_centre).evaluations + 6) / m;
        const double q = bound_a[i].radius / cheap_bounding_radius(a);
        ratio_sum += q / m, ratio_min = std::min(ratio_min, q);
      }
      bcost << gname << "," << m << "," << us << "," << calls << "," << ratio_sum << "," << ratio_min << "\n";
      std::printf("exact bound %s: %.0f us and %.0f support calls per shape; exact / old radius: mean %.3f, min %.3f\n",
                  gname.c_str(), us, calls, ratio_sum, ratio_min);
    }
    // Warm: the pair after a typical DEM step (relative motion 1e-4 of the size).
    std::mt19937_64 rng(77 + int(g));
    std::vector<Perturbed> moved;
    moved.reserve(cases.size());
    for (const auto& k : cases) {
      PosedShape b = k.b();
      b.position += 1e-4 * k.mean_radius * validation::random_unit(rng);
      b.rotation = Eigen::AngleAxisd(1e-4, validation::random_unit(rng)).toRotationMatrix() * b.rotation;
      moved.push_back({k.a(), b});
    }
    for (const auto& cfg : full ? configs() : std::vector<Config>{}) {
      for (const char* start : {"cold", "warm"}) {
        const bool warm = std::string(start) == "warm";
        if (warm && cfg.name.find("tol") != std::string::npos) continue;
        std::vector<Vec3> normals(cases.size(), Vec3::Zero());
        if (warm)
          for (std::size_t i = 0; i < cases.size(); ++i)
            collide(cases[i].a(), cases[i].b(), cfg.opt, &normals[i], &bound_a[i], &bound_b[i]);
        std::vector<Result> res(cases.size());
        std::vector<PosedShape> as, bs;
        for (std::size_t i = 0; i < cases.size(); ++i) {
          as.push_back(warm ? moved[i].a : cases[i].a());
          bs.push_back(warm ? moved[i].b : cases[i].b());
        }
        // Time: best of 3 passes over all pairs.
        double best = INFINITY;
        for (int rep = 0; rep < 3; ++rep) {
          std::vector<Vec3> w = normals;
          const double t0 = cpu_seconds();
          for (std::size_t i = 0; i < cases.size(); ++i)
            res[i] = collide(as[i], bs[i], cfg.opt, warm ? &w[i] : nullptr, &bound_a[i], &bound_b[i]);
          const double t1 = cpu_seconds();
          best = std::min(best, (t1 - t0) * 1e9 / double(cases.size()));
        }
        Row row{gname, cfg.name, start, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, best, 0, 0, 0, 0};
        std::vector<double> pe, de, cl, pe_true, de_true;
        double it_sum = 0;
        std::map<int, int> it_hist;
        for (std::size_t i = 0; i < cases.size(); ++i) {
          const Result& r = res[i];
          const auto& k = cases[i];
          if (!(std::isfinite(r.depth) && r.normal.allFinite() && r.point_a.allFinite())) ++row.nan;
          if (!warm && !r.touching) ++row.missed;
          if (warm && r.touching != collide(as[i], bs[i], cfg.opt, nullptr, &bound_a[i], &bound_b[i]).touching) ++row.missed;
          if (r.status == Status::NotConverged) ++row.not_converged;
          it_sum += r.iterations;
          ++it_hist[r.iterations];
          cl.push_back(r.support_calls);
          if (warm) continue;  // the exact answer is only known for the constructed pose
          const double p = std::max((r.point_a - k.point_a).norm(), (r.point_b - k.point_b).norm()) / k.mean_radius;
          const double d = std::abs(r.depth - k.depth) / k.depth;
          // A shallower common-normal solution than the constructed one is a correct answer
          // (the constructed depth is an upper bound); count it apart.
          const bool shallower = r.depth < k.depth * (1 - 1e-6) && r.status == Status::Converged;
          if (shallower) ++row.shallower;
          pe.push_back(p);
          de.push_back(d);
          if (!shallower) pe_true.push_back(p), de_true.push_back(d);
        }
        if (!warm) {
          row.p50_pt = quantile(pe, 0.5), row.p95_pt = quantile(pe, 0.95), row.p999_pt = quantile(pe, 0.999);
          row.max_pt = *std::max_element(pe.begin(), pe.end());
          row.p50_d = quantile(de, 0.5), row.p95_d = quantile(de, 0.95), row.p999_d = quantile(de, 0.999);
          row.max_d = *std::max_element(de.begin(), de.end());
          row.frac_pt_1e3 = double(std::count_if(pe.begin(), pe.end(), [](double e) { return e < 1e-3; })) / pe.size();
          row.frac_d_1e3 = double(std::count_if(de.begin(), de.end(), [](double e) { return e < 1e-3; })) / de.size();
          row.frac_pt_1e3_true =
              double(std::count_if(pe_true.begin(), pe_true.end(), [](double e) { return e < 1e-3; })) / pe_true.size();
          row.frac_d_1e3_true =
              double(std::count_if(de_true.begin(), de_true.end(), [](double e) { return e < 1e-3; })) / de_true.size();
          std::ofstream cdf(out / ("cdf_" + gname + "_" + cfg.name + ".csv"));
          cdf << "error_point,error_depth,cdf\n";
          std::sort(pe.begin(), pe.end());
          std::sort(de.begin(), de.end());
          for (std::size_t i = 0; i < pe.size(); i += std::max<std::size_t>(1, pe.size() / 500))
            cdf << std::max(pe[i], 1e-17) << "," << std::max(de[i], 1e-17) << "," << double(i + 1) / pe.size() << "\n";
          cdf << std::max(pe.back(), 1e-17) << "," << std::max(de.back(), 1e-17) << ",1\n";
        }
        row.mean_iter = it_sum / cases.size();
        row.mean_calls = 0;
        for (double c : cl) row.mean_calls += c / cl.size();
        row.p50_calls = quantile(cl, 0.5), row.p95_calls = quantile(cl, 0.95);
        rows.push_back(row);
        const std::string tag = cfg.name + (warm ? "-warm" : "");
        for (auto [k, v] : it_hist) iters << gname << "," << tag << "," << k << "," << double(v) / cases.size() << "\n";
        std::sort(cl.begin(), cl.end());
        for (std::size_t i = 0; i < cl.size(); ++i)
          if (i + 1 == cl.size() || cl[i + 1] != cl[i]) calls_csv << gname << "," << tag << "," << cl[i] << "," << double(i + 1) / cl.size() << "\n";
      }
    }
    // Separated pairs: how fast they are excluded (seed Fig. 15).
    const auto far = validation::random_cases(g, n, -0.25, 0.0, 2000 + int(g));
    std::vector<Bound> far_a, far_b;
    for (const auto& k : far) far_a.push_back(bound(k.a())), far_b.push_back(bound(k.b()));
    std::map<int, int> hist;
    int pre = 0, touching = 0;
    for (std::size_t i = 0; i < far.size(); ++i) {
      const auto& k = far[i];
      const Result r = collide(k.a(), k.b(), Options{}, nullptr, &far_a[i], &far_b[i]);
      touching += r.touching && k.depth < -1e-12;
      if (r.method == Method::None) ++pre;
      else ++hist[r.iterations];
    }
    const int rest = int(far.size()) - pre;
    double cum = 0;
    for (auto [k, v] : hist) {
      cum += double(v) / rest;
      sep << gname << "," << double(pre) / far.size() << "," << k << "," << double(v) / rest << "," << cum << "\n";
    }
    std::printf("separated %s: %d/%d rejected by the bounding prefilter; of the rest %.3f excluded at 0, %.3f within 1, %.3f within 2, %.3f within 3 iterations; wrongly touching: %d\n",
                gname.c_str(), pre, int(far.size()), double(hist[0]) / rest, double(hist[0] + hist[1]) / rest,
                double(hist[0] + hist[1] + hist[2]) / rest, double(hist[0] + hist[1] + hist[2] + hist[3]) / rest, touching);

    // Prefilter, old (O(1) radii) against exact (radius + posed boxes), on three sets:
    // the contacts above (none may be rejected), the separated pairs above (gap <= 0.25),
    // and neighbour-list pairs: the same shapes, both randomly rotated, centres at a uniform
    // random distance within the old radii's reach (what a sphere broad phase hands over).
    {
      std::vector<PosedShape> as, bs;
      for (const auto& k : cases) as.push_back(k.a()), bs.push_back(k.b());
      prows.push_back(measure_prefilter(gname, "contacts", as, bs, bound_a, bound_b, true));
      as.clear(), bs.clear();
      for (const auto& k : far) as.push_back(k.a()), bs.push_back(k.b());
      prows.push_back(measure_prefilter(gname, "separated-0.25", as, bs, far_a, far_b, false));
      std::mt19937_64 rng(3000 + int(g));
      for (std::size_t i = 0; i < far.size(); ++i) {
        PosedShape a = far[i].a(), b = far[i].b();
        a.rotation = validation::random_rotation(rng).toRotationMatrix();
        b.rotation = validation::random_rotation(rng).toRotationMatrix();
        const double reach = cheap_bounding_radius(a) + cheap_bounding_radius(b);
        const Vec3 u = validation::random_unit(rng);
        // The touching distance along u (the overlapping set of offsets is an interval:
        // the Minkowski difference is convex), by bisection on the detector.
        double lo = 0, hi = reach;
        for (int it = 0; it < 40; ++it) {
          const double mid = 0.5 * (lo + hi);
          b.position = a.position + mid * u;
          (collide(a, b, Options{}, nullptr, &far_a[i], &far_b[i]).touching ? lo : hi) = mid;
        }
        // DEM-like: overlaps up to 1 % of the size, the rest apart up to the old reach.
        const double d = std::uniform_real_distribution<double>(lo - 0.01 * far[i].mean_radius, reach)(rng);
        b.position = a.position + d * u;
        as[i] = a, bs[i] = b;
      }
      prows.push_back(measure_prefilter(gname, "neighbour-list", as, bs, far_a, far_b, false));
    }
  }

  {
    std::ofstream pf(out / "prefilter.csv");
    pf << "group,set,pairs,apart,old_rejected,exact_sphere_rejected,exact_rejected,world_aabb_rejected,"
          "exact_or_world_aabb_rejected,posed_box_world_aabb_rejected,ns_prefilter_old,ns_prefilter_exact,ns_collide_old,"
          "ns_collide_exact,missed\n";
    std::printf("\n| group, set | pairs | apart (detector) | rejected: old radius | exact sphere | exact sphere + posed boxes (new) | "
                "posed boxes' world AABBs alone | support-exact world AABBs alone | new or support-exact world AABBs | "
                "prefilter ns old / new | collide ns old / new | missed |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& r : prows) {
      char buf[512];
      std::snprintf(buf, sizeof buf, "%s,%s,%d,%d,%d,%d,%d,%d,%d,%d,%.1f,%.1f,%.0f,%.0f,%d\n", r.group.c_str(), r.set.c_str(),
                    r.pairs, r.apart, r.old_rej, r.sphere_rej, r.new_rej, r.waabb_rej, r.new_or_waabb_rej, r.box_aabb_rej,
                    r.ns_old, r.ns_new, r.ns_collide_old, r.ns_collide_new, r.missed);
      pf << buf;
      auto pc = [&](int k) { return 100.0 * k / std::max(1, r.pairs); };
      std::printf("| %s, %s | %d | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.1f %% | %.0f / %.0f | %.0f / %.0f | %d |\n",
                  r.group.c_str(), r.set.c_str(), r.pairs, pc(r.apart), pc(r.old_rej), pc(r.sphere_rej), pc(r.new_rej),
                  pc(r.box_aabb_rej), pc(r.waabb_rej), pc(r.new_or_waabb_rej), r.ns_old, r.ns_new, r.ns_collide_old, r.ns_collide_new,
                  r.missed);
    }
  }
  if (!full) return 0;

  std::ofstream sum(out / "summary.csv");
  sum << "group,config,start,p50_point,p95_point,p999_point,max_point,p50_depth,p95_depth,p999_depth,max_depth,"
         "frac_point_lt_1e-3,frac_depth_lt_1e-3,frac_point_lt_1e-3_excl_shallower,frac_depth_lt_1e-3_excl_shallower,mean_iterations,mean_calls,p50_calls,p95_calls,ns_per_detection,"
         "missed,nan,not_converged,shallower\n";
  std::printf("\n| group | config | start | point err p50 / p99.9 / max | depth err p50 / p99.9 / max | <1e-3 (pt, d) | <1e-3 excl. shallower | iter mean | calls mean / p50 / p95 | ns | missed | NaN | not conv. | shallower |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Row& r : rows) {
    char buf[1024];
    std::snprintf(buf, sizeof buf, "%s,%s,%s,%.3g,%.3g,%.3g,%.3g,%.3g,%.3g,%.3g,%.3g,%.5f,%.5f,%.5f,%.5f,%.3f,%.3f,%.0f,%.0f,%.0f,%d,%d,%d,%d\n",
                  r.group.c_str(), r.config.c_str(), r.start.c_str(), r.p50_pt, r.p95_pt, r.p999_pt, r.max_pt, r.p50_d,
                  r.p95_d, r.p999_d, r.max_d, r.frac_pt_1e3, r.frac_d_1e3, r.frac_pt_1e3_true, r.frac_d_1e3_true, r.mean_iter, r.mean_calls, r.p50_calls,
                  r.p95_calls, r.ns, r.missed, r.nan, r.not_converged, r.shallower);
    sum << buf;
    if (r.start == "warm")
      std::printf("| %s | %s | warm | - | - | - | - | %.2f | %.2f / %.0f / %.0f | %.0f | %d | %d | %d | - |\n", r.group.c_str(),
                  r.config.c_str(), r.mean_iter, r.mean_calls, r.p50_calls, r.p95_calls, r.ns, r.missed, r.nan,
                  r.not_converged);
    else
      std::printf("| %s | %s | cold | %.1e / %.1e / %.1e | %.1e / %.1e / %.1e | %.4f, %.4f | %.4f, %.4f | %.2f | %.2f / %.0f / %.0f | %.0f | %d | %d | %d | %d |\n",
                  r.group.c_str(), r.config.c_str(), r.p50_pt, r.p999_pt, r.max_pt, r.p50_d, r.p999_d, r.max_d,
                  r.frac_pt_1e3, r.frac_d_1e3, r.frac_pt_1e3_true, r.frac_d_1e3_true, r.mean_iter, r.mean_calls, r.p50_calls,
                  r.p95_calls, r.ns, r.missed,
                  r.nan, r.not_converged, r.shallower);
  }
  const auto& c = counters();
  std::printf("\ncounters: not_converged %ld, gjk_fallbacks %ld, erosion_grown %ld, lm_restarts %ld, second_starts %ld\n",
              c.not_converged.load(), c.gjk_fallbacks.load(), c.erosion_grown.load(), c.lm_restarts.load(),
              c.second_starts.load());
  return 0;
}
