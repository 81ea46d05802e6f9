// grains ct VOLUME -o LIB.json: every grain of a labelled CT volume fitted into one library,
// with its label, its pose in the specimen frame, its fit report and its descriptors
// (docs/ct.md). Grains cut by the image border and labels under --min-voxels are left out
// and counted; a grain that fails is reported and the others go on (exit 3).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <map>
#include <memory>
#include <sstream>

#include "commands.h"
#include "grains/demio/progress.h"
#include "grains/library/library.h"
#include "grains/volume/ct.h"
#include "grains/volume/synthetic.h"
#include "grains/volume/volume.h"

namespace grains::cli {
namespace {

struct CtArgs {
  std::string input, output;
  std::string voxel_size, origin, raw_dims, raw_type, raw_byte_order = "little";
  std::int64_t raw_offset = 0;
  std::int64_t background = 0, min_voxels = 100;
  bool include_cut = false;
  double sigma = 0.75;
  std::size_t max_vertices = 5000;
  std::string solver = "ceres", objective = "radial";
  std::size_t max_points = 0;
  int starts = 3, threads = 0;
  bool quiet = false;
};

// "S" or "A,B,C" (commas or spaces) -> 3 numbers.
std::vector<double> triple(const std::string& option, const std::string& text, bool allow_one) {
  std::string s = text;
  for (auto& c : s)
    if (c == ',') c = ' ';
  std::istringstream ss(s);
  std::vector<double> v;
  std::string tok;
  while (ss >> tok) {
    char* end = nullptr;
    const double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end) throw Exit(BadInput, option + ": \"" + tok + "\" is not a number");
    v.push_back(x);
  }
  if (allow_one && v.size() == 1) v = {v[0], v[0], v[0]};
  if (v.size() != 3)
    throw Exit(BadInput, option + ": expected " + std::string(allow_one ? "1 or " : "") + "3 numbers, found \"" + text + "\"");
  return v;
}

void run(const CtArgs& a) {
  volume::ReadOptions ro;
  if (!a.voxel_size.empty()) {
    const auto s = triple("--voxel-size", a.voxel_size, true);
    for (double x : s)
      if (!(x > 0)) throw Exit(BadInput, "--voxel-size: " + std::to_string(x) + " must be > 0");
    ro.spacing = Vec3(s[0], s[1], s[2]);
  }
  if (!a.origin.empty()) {
    const auto o = triple("--origin", a.origin, false);
    ro.origin = Vec3(o[0], o[1], o[2]);
  }
  if (!a.raw_dims.empty()) {
    const auto d = triple("--raw-dims", a.raw_dims, false);
    std::array<std::int64_t, 3> dims{};
    for (int i = 0; i < 3; ++i) {
      if (d[i] < 1 || d[i] != std::floor(d[i]))
        throw Exit(BadInput, "--raw-dims: " + std::to_string(d[i]) + " must be a positive integer");
      dims[i] = static_cast<std::int64_t>(d[i]);
    }
    ro.raw_dims = dims;
  }
  if (!a.raw_type.empty()) {
    ro.raw_type = volume::parse_sample_type(a.raw_type);
    if (!ro.raw_type) throw Exit(BadInput, "--raw-type: \"" + a.raw_type + "\" is not uint8, uint16, uint32, int8, int16 or int32");
  }
  ro.raw_byte_order = a.raw_byte_order == "big" ? volume::ByteOrder::Big : volume::ByteOrder::Little;
  ro.raw_offset = a.raw_offset;
  if (a.background < 0 || a.background > 0xffffffffll)
    throw Exit(BadInput, "--background: " + std::to_string(a.background) + " is not a label (0 .. 2^32-1)");
  if (a.min_voxels < 1) throw Exit(BadInput, "--min-voxels: " + std::to_string(a.min_voxels) + " must be >= 1");
  if (!(a.sigma >= 0) || a.sigma > 5) throw Exit(BadInput, "--sigma: " + std::to_string(a.sigma) + " must lie in [0, 5] voxels");

  volume::CtOptions co;
  co.background = static_cast<std::uint32_t>(a.background);
  co.min_voxels = a.min_voxels;
  co.include_cut = a.include_cut;
  co.surface.sigma = a.sigma;
  co.surface.max_vertices = a.max_vertices;
  co.threads = a.threads;
  try {
    co.fit.solver = fit::parse_solver(a.solver);
    co.fit.objective = fit::parse_objective(a.objective);
    co.fit.max_points = a.max_points;
    // A grain's surface is a smooth, noise-free cloud of thousands of vertices: a well-spread
    // subsample of 1000 grown until the fit settles (docs/fit.md, "Big clouds") fits it as
    // closely as all of them, and the screening of the starts needs fewer still.
    co.fit.subsample_above = 1500;
    co.fit.subsample_start = 1000;
    co.fit.screening_points = 1000;
    co.fit.starts = a.starts;
    co.fit.validate();
  } catch (const fit::FitError& e) {
    throw Exit(BadInput, e.what());
  }

  dem::ProgressBar::Options po;
  po.label = "ct";
  po.unit = "grains";
  po.terminal = a.quiet ? 0 : -1;
  std::unique_ptr<dem::ProgressBar> bar;
  // Streamed: the volume is read twice a slice at a time, never held whole (docs/ct.md).
  volume::LabelVolume v;
  volume::CtResult r;
  try {
    r = volume::ct_library_streamed(
        a.input, ro, co,
        [&](std::size_t done, std::size_t total) {
          if (!bar) bar = std::make_unique<dem::ProgressBar>(total, po);
          bar->update(done);
        },
        &v);
  } catch (const volume::VolumeError& e) {
    throw Exit(BadInput, e.what());
  }
  if (bar) bar->finish();

  for (const auto& f : r.failures) std::cerr << "grains ct: label " << f.label << ": " << f.message << "\n";
  r.library.info = {{"generator", "grains ct"},
                    {"volume", a.input},
                    {"format", volume::to_string(volume::format_of(a.input))},
                    {"dims", v.dims},
                    {"voxel_size", {v.spacing.x(), v.spacing.y(), v.spacing.z()}},
                    {"origin", {v.origin.x(), v.origin.y(), v.origin.z()}},
                    {"frame", "specimen: voxel (i,j,k) centre at origin + (i sx, j sy, k sz)"},
                    {"background", a.background},
                    {"min_voxels", a.min_voxels},
                    {"include_cut", a.include_cut},
                    {"surface_sigma_voxels", a.sigma},
                    {"surface_max_vertices", a.max_vertices},
                    {"solver", a.solver},
                    {"objective", a.objective},
                    {"labels", r.labels},
                    {"fitted", r.library.particles.size()},
                    {"left_out_small", r.small},
                    {"cut_by_border", r.cut},
                    {"left_out_cut_by_border", a.include_cut ? 0 : r.cut},
                    {"small_labels", r.small_labels},
                    {"cut_labels", r.cut_labels},
                    {"failed", r.failures.size()},
                    {"peak_slices_held", r.peak_slices},
                    {"seconds", r.seconds}};
  std::cout << a.input << ": " << v.dims[0] << "x" << v.dims[1] << "x" << v.dims[2] << " voxels of "
            << v.spacing.x() << " x " << v.spacing.y() << " x " << v.spacing.z() << ", " << r.labels << " labels: "
            << r.library.particles.size() << " fitted, " << r.small << " under " << a.min_voxels << " voxels, "
            << r.cut << " cut by the border" << (a.include_cut ? " (kept)" : "") << ", " << r.failures.size()
            << " failed, " << r.seconds << " s\n";
  if (r.library.particles.empty()) {
    if (!r.failures.empty()) throw Exit(Failure, "every grain failed; " + a.output + " not written");
    throw Exit(BadInput, a.input + ": no grain to fit (" + std::to_string(r.labels) + " labels, " +
                             std::to_string(r.small) + " too small, " + std::to_string(r.cut) +
                             " cut by the border); " + a.output + " not written");
  }
  try {
    library::write_library(r.library, a.output);
  } catch (const library::LibraryError& e) {
    throw Exit(Failure, e.what());
  }
  std::cout << "wrote " << a.output << ": " << r.library.particles.size() << " particles\n";
  if (!r.failures.empty())
    throw Exit(PartialFailure, std::to_string(r.failures.size()) + " of " +
                                   std::to_string(r.failures.size() + r.library.particles.size()) + " grains failed");
}

void setup(CLI::App& sub) {
  auto a = std::make_shared<CtArgs>();
  sub.add_option("volume", a->input, "labelled volume: .raw .nrrd .nhdr .vti .tif/.tiff, or a folder of .tif slices")
      ->required();
  sub.add_option("-o,--output", a->output, "particle library to write (JSON)")->required();
  sub.add_option("--voxel-size", a->voxel_size, "S or SX,SY,SZ: overrides the file's voxel size");
  sub.add_option("--origin", a->origin, "X,Y,Z of voxel (0,0,0)'s centre: overrides the file's");
  sub.add_option("--raw-dims", a->raw_dims, "NX,NY,NZ of a headerless .raw");
  sub.add_option("--raw-type", a->raw_type, "sample type of a headerless .raw (uint8, uint16, uint32, int8, int16, int32)");
  sub.add_option("--raw-byte-order", a->raw_byte_order, "little (default) or big")->check(CLI::IsMember({"little", "big"}));
  sub.add_option("--raw-offset", a->raw_offset, "bytes before the samples of a headerless .raw");
  sub.add_option("--background", a->background, "label of the pores (default 0)");
  sub.add_option("--min-voxels", a->min_voxels, "smaller labels are left out and counted (default 100)");
  sub.add_flag("--include-cut", a->include_cut, "also fit grains cut by the image border (flagged in the report)");
  sub.add_option("--sigma", a->sigma, "surface smoothing, voxels (default 0.75)");
  sub.add_option("--max-vertices", a->max_vertices, "surfaces with more vertices are decimated first (default 5000; 0: never)");
  sub.add_option("--solver", a->solver, "ceres (default) or ipopt")->check(CLI::IsMember({"ceres", "ipopt"}));
  sub.add_option("--objective", a->objective, "radial (default) or inside-outside")
      ->check(CLI::IsMember({"radial", "inside-outside"}));
  sub.add_option("--max-points", a->max_points, "surface points per fit's final solve, a stride subsample (default 0: a voxel-grid subsample of 1000 points, doubled until the fit settles)");
  sub.add_option("--starts", a->starts, "axis assignments tried, 1..3 (default 3)");
  sub.add_option("--threads", a->threads, "grains fitted in parallel (default: all cores)");
  sub.add_flag("-q,--quiet", a->quiet, "no progress bar");
  sub.callback([a] { run(*a); });
}

const Registrar reg("ct", "fit every grain of a labelled CT volume into a library at its scanned pose", setup);

// grains ct-synth -o VOLUME [--truth TRUTH.json]: a synthetic labelled specimen of known grains.
struct SynthArgs {
  std::string output, truth, dims = "96,96,96", type = "uint16";
  double voxel_size = 1, vpd = 20, spread = 0.15, touching = 0.4, blur = 0.7, noise = 0.08;
  int grains = 0, attempts = 400;
  std::uint64_t seed = 1;
  bool allow_cut = false, gzip = false;
};

void run_synth(const SynthArgs& a) {
  volume::SpecimenOptions o;
  const auto d = triple("--dims", a.dims, true);
  for (int i = 0; i < 3; ++i) {
    if (d[i] < 8 || d[i] > 4096 || d[i] != std::floor(d[i]))
      throw Exit(BadInput, "--dims: " + std::to_string(d[i]) + " must be an integer in [8, 4096]");
    o.dims[i] = static_cast<std::int64_t>(d[i]);
  }
  if (!(a.voxel_size > 0)) throw Exit(BadInput, "--voxel-size: must be > 0");
  if (!(a.vpd >= 3)) throw Exit(BadInput, "--voxels-per-diameter: " + std::to_string(a.vpd) + " must be >= 3");
  if (!(a.spread >= 0 && a.spread < 1)) throw Exit(BadInput, "--spread: must lie in [0, 1)");
  if (!(a.touching >= 0 && a.touching <= 1)) throw Exit(BadInput, "--touching: must lie in [0, 1]");
  if (!(a.blur >= 0) || !(a.noise >= 0)) throw Exit(BadInput, "--blur and --noise must be >= 0");
  o.voxel_size = a.voxel_size;
  o.voxels_per_diameter = a.vpd;
  o.diameter_spread = a.spread;
  o.grains = a.grains;
  o.attempts = a.attempts;
  o.touching = a.touching;
  o.allow_cut = a.allow_cut;
  o.voxelise.blur_sigma = a.blur;
  o.voxelise.noise_sigma = a.noise;
  o.voxelise.seed = a.seed;
  volume::WriteOptions w;
  const auto t = volume::parse_sample_type(a.type);
  if (!t) throw Exit(BadInput, "--type: \"" + a.type + "\" is not a sample type");
  w.type = *t;
  w.gzip = a.gzip;
  const volume::VolumeFormat f = volume::format_of(a.output);
  if (f == volume::VolumeFormat::Unknown && !a.output.empty() && a.output.back() != '/')
    throw Exit(BadInput, a.output + ": unknown volume format (.raw .nrrd .vti .tif, or a folder ending in /)");
  const volume::SyntheticSpecimen s = volume::make_specimen(o);
  try {
    volume::write_volume(s.volume, a.output, f == volume::VolumeFormat::Unknown ? volume::VolumeFormat::TiffFolder : f, w);
    if (!a.truth.empty()) library::write_library(volume::truth_library(s), a.truth);
  } catch (const std::exception& e) {
    throw Exit(Failure, e.what());
  }
  std::size_t cut = 0;
  for (const auto& g : s.grains) cut += g.cut_by_border;
  std::cout << "wrote " << a.output << ": " << o.dims[0] << "x" << o.dims[1] << "x" << o.dims[2] << ", "
            << s.grains.size() << " grains (" << cut << " cut by the border)"
            << (a.truth.empty() ? "" : ", truth " + a.truth) << "\n";
}

void setup_synth(CLI::App& sub) {
  auto a = std::make_shared<SynthArgs>();
  sub.add_option("-o,--output", a->output, "volume to write (.raw .nrrd .vti .tif, or DIR/ for TIFF slices)")->required();
  sub.add_option("--truth", a->truth, "library of the true grains (labels, shapes, poses)");
  sub.add_option("--dims", a->dims, "N or NX,NY,NZ voxels (default 96)");
  sub.add_option("--voxel-size", a->voxel_size, "physical size of a voxel (default 1)");
  sub.add_option("--voxels-per-diameter", a->vpd, "equivalent diameter of a grain in voxels (default 20)");
  sub.add_option("--spread", a->spread, "+- relative spread of the diameter (default 0.15)");
  sub.add_option("--grains", a->grains, "grains to place (default 0: as many as fit)");
  sub.add_option("--attempts", a->attempts, "failed placements before stopping (default 400)");
  sub.add_option("--touching", a->touching, "probability that a grain touches another (default 0.4)");
  sub.add_flag("--allow-cut", a->allow_cut, "grains may cross the image border");
  sub.add_option("--blur", a->blur, "Gaussian blur of the grey image, voxels (default 0.7)");
  sub.add_option("--noise", a->noise, "Gaussian noise of the grey image (default 0.08)");
  sub.add_option("--seed", a->seed, "random seed (default 1)");
  sub.add_option("--type", a->type, "sample type (default uint16)");
  sub.add_flag("--gzip", a->gzip, "compress (NRRD gzip, VTI zlib, TIFF deflate)");
  sub.callback([a] { run_synth(*a); });
}

const Registrar reg_synth("ct-synth", "write a synthetic labelled CT specimen of known grains (and its truth)", setup_synth);

// grains ct-score TRUTH.json FITTED.json: recovered grains against the truth, by label.
void run_score(const std::string& truth_path, const std::string& fitted_path, bool json_out) {
  library::Library truth, fitted;
  try {
    truth = library::read_library(truth_path);
    fitted = library::read_library(fitted_path);
  } catch (const library::LibraryError& e) {
    throw Exit(BadInput, e.what());
  }
  std::map<std::int64_t, const library::Particle*> by_label;
  for (const auto& p : truth.particles)
    if (p.label) by_label[*p.label] = &p;
  std::vector<double> vol, centre, axis, iou;
  nlohmann::json rows = nlohmann::json::array();
  std::size_t unmatched = 0;
  for (const auto& p : fitted.particles) {
    const auto it = p.label ? by_label.find(*p.label) : by_label.end();
    if (it == by_label.end()) {
      ++unmatched;
      continue;
    }
    const volume::RecoveryScore s = volume::score_recovery(volume::grain_from_particle(*it->second), p);
    vol.push_back(std::abs(s.volume_error));
    centre.push_back(s.centre_error);
    if (std::isfinite(s.axis_error_deg)) axis.push_back(s.axis_error_deg);
    iou.push_back(s.iou);
    rows.push_back({{"label", *p.label}, {"volume_error", s.volume_error}, {"centre_error", s.centre_error},
                    {"axis_error_deg", std::isfinite(s.axis_error_deg) ? nlohmann::json(s.axis_error_deg) : nlohmann::json(nullptr)},
                    {"iou", s.iou}});
  }
  auto stat = [](std::vector<double> v) {
    if (v.empty()) return nlohmann::json(nullptr);
    std::sort(v.begin(), v.end());
    double m = 0;
    for (double x : v) m += x;
    return nlohmann::json{{"mean", m / v.size()}, {"min", v.front()}, {"median", v[v.size() / 2]}, {"p90", v[(v.size() * 9) / 10 < v.size() ? (v.size() * 9) / 10 : v.size() - 1]}, {"max", v.back()}};
  };
  const nlohmann::json summary = {{"matched", rows.size()},
                                  {"unmatched", unmatched},
                                  {"truth_grains", truth.particles.size()},
                                  {"abs_volume_error", stat(vol)},
                                  {"centre_error_over_d", stat(centre)},
                                  {"axis_error_deg", stat(axis)},
                                  {"iou", stat(iou)}};
  if (json_out) {
    std::cout << nlohmann::json{{"summary", summary}, {"grains", rows}}.dump(1) << "\n";
  } else {
    std::cout << summary.dump(1) << "\n";
  }
  if (rows.empty()) throw Exit(BadInput, fitted_path + ": no particle whose label is in " + truth_path);
}

void setup_score(CLI::App& sub) {
  auto truth = std::make_shared<std::string>();
  auto fitted = std::make_shared<std::string>();
  auto json_out = std::make_shared<bool>(false);
  sub.add_option("truth", *truth, "truth library (grains ct-synth --truth)")->required();
  sub.add_option("fitted", *fitted, "library written by grains ct")->required();
  sub.add_flag("--json", *json_out, "per-grain rows as well as the summary");
  sub.callback([=] { run_score(*truth, *fitted, *json_out); });
}

const Registrar reg_score("ct-score", "score a grains ct library against a synthetic specimen's truth", setup_score);

}  // namespace
}  // namespace grains::cli
