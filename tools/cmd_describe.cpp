// grains describe INPUT... [--json] [-o FILE] [--threads N]: morphology descriptors of scan
// files (meshes, or the convex hull of point clouds) and of the fitted shapes of a particle
// library (INPUT ending in .json). Files, directories and globs; in a batch every failure is
// reported and the other inputs still run: exit 3 if some failed, 2 if all did.
// Definitions of every descriptor: docs/morphology.md.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "grains/io/scan.h"
#include "grains/library/library.h"
#include "grains/morphology/descriptors.h"
#include "grains/shape/output_file.h"

namespace grains::cli {
namespace {

namespace fs = std::filesystem;
using morphology::Descriptors;

// One described grain: a scan file, or one particle of a library.
struct Entry {
  std::string file;
  std::string id;          // library particle id; empty for a scan
  Descriptors d;
  std::string scan_format;  // scans only
  Vec3 offset = Vec3::Zero();
};

// The outcome of one INPUT file: its grains, or the error that stopped it.
struct Outcome {
  std::vector<Entry> entries;
  std::string error;
};

bool is_library(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".json";
}

// A particle library: the descriptors of each particle's fitted (or generated) shape.
Outcome describe_library_file(const std::string& path) {
  Outcome out;
  const library::Library lib = library::read_library(path);
  if (lib.particles.empty()) throw std::runtime_error(path + ": library holds no particles");
  for (const auto& p : lib.particles) {
    Entry e;
    e.file = path;
    e.id = p.id;
    e.d = morphology::describe_shape(p.shape);
    out.entries.push_back(std::move(e));
  }
  return out;
}

Outcome describe_file(const std::string& path) {
  Outcome out;
  try {
    if (is_library(path)) return describe_library_file(path);
    const io::Scan scan = io::read_scan(path);
    Entry e;
    e.file = path;
    e.d = morphology::describe_scan(scan);
    e.scan_format = io::to_string(scan.format);
    e.offset = scan.offset;
    out.entries.push_back(std::move(e));
  } catch (const std::exception& ex) {
    out.error = ex.what();
    // Messages from the readers already start with the file name.
    if (out.error.rfind(path, 0) != 0) out.error = path + ": " + out.error;
  }
  return out;
}

std::string num(const std::optional<double>& v, int prec = 6) {
  if (!v) return "-";
  std::ostringstream s;
  s.precision(prec);
  s << *v;
  return s.str();
}

void print_axes(std::ostream& o, const char* label, const std::optional<morphology::AxisDescriptors>& a) {
  char buf[256];
  if (!a) {
    std::snprintf(buf, sizeof buf, "  %-20s undefined\n", label);
    o << buf;
    return;
  }
  std::snprintf(buf, sizeof buf, "  %-20s %-11.5g %-11.5g %-11.5g %-6.3f %-6.3f %-6.3f %-9s %-6.3f %-6.3f\n", label,
                a->L, a->I, a->S, a->elongation, a->flatness, a->s_over_l, morphology::to_string(a->zingg),
                a->krumbein_sphericity, a->sneed_folk_sphericity);
  o << buf;
}

void print_human(std::ostream& o, const Entry& e) {
  const Descriptors& d = e.d;
  o << e.file;
  if (!e.id.empty()) o << "  particle " << e.id;
  o << "\n  " << d.source;
  if (!e.scan_format.empty()) o << ", " << e.scan_format;
  o << ", " << d.points << " points, " << d.triangles << " triangles";
  if (!e.scan_format.empty()) o << "; centred by offset (" << e.offset.x() << ", " << e.offset.y() << ", " << e.offset.z() << ")";
  o << "\n";
  auto row = [&](const char* label, const std::optional<double>& v) {
    char buf[512];
    if (v)
      std::snprintf(buf, sizeof buf, "  %-24s %s\n", label, num(v).c_str());
    else
      std::snprintf(buf, sizeof buf, "  %-24s undefined\n", label);
    o << buf;
  };
  row("volume", d.volume);
  row("surface area", d.surface_area);
  row("equivalent diameter", d.equivalent_diameter);
  row("Wadell sphericity", d.wadell_sphericity);
  row("convexity V/V_hull", d.convexity);
  row("convex hull volume", d.hull_volume);
  row("convex hull area", d.hull_area);
  char buf[256];
  std::snprintf(buf, sizeof buf, "  %-20s %-11s %-11s %-11s %-6s %-6s %-6s %-9s %-6s %-6s\n", "axes (full lengths)", "L",
                "I", "S", "I/L", "S/I", "S/L", "Zingg", "Krumb.", "S&F");
  o << buf;
  print_axes(o, "inertia ellipsoid", d.inertia_ellipsoid);
  print_axes(o, "min-volume box", d.min_volume_box);
  if (d.orientation)
    std::snprintf(buf, sizeof buf, "  %-24s %.4f (eigenvalues %.4f %.4f %.4f)\n", "orientation anisotropy",
                  d.orientation->anisotropy, d.orientation->eigenvalues[0], d.orientation->eigenvalues[1],
                  d.orientation->eigenvalues[2]);
  else
    std::snprintf(buf, sizeof buf, "  %-24s undefined\n", "orientation anisotropy");
  o << buf;
  if (d.asymmetry) {
    std::snprintf(buf, sizeof buf, "  %-24s x %.4f  y %.4f  z %.4f\n", "asymmetry (r+-r-)/(r++r-)", (*d.asymmetry)[0],
                  (*d.asymmetry)[1], (*d.asymmetry)[2]);
    o << buf;
  }
  if (d.angularity) {
    std::snprintf(buf, sizeof buf, "  %-24s %.4f (e1 %.4f, e2 %.4f)\n", "angularity", d.angularity->index,
                  d.angularity->e1, d.angularity->e2);
    o << buf;
  }
  // Each distinct reason once, with the descriptors it makes undefined.
  std::vector<std::pair<std::string, std::string>> reasons;
  for (const auto& [key, why] : d.undefined) {
    auto it = std::find_if(reasons.begin(), reasons.end(), [&](const auto& r) { return r.first == why; });
    if (it == reasons.end())
      reasons.emplace_back(why, key);
    else
      it->second += ", " + key;
  }
  for (const auto& [why, keys] : reasons) o << "  undefined (" << keys << "): " << why << "\n";
  for (const auto& n : d.notes) o << "  note: " << n << "\n";
  o << "\n";
}

nlohmann::json entry_json(const Entry& e) {
  nlohmann::json j = {{"file", e.file}};
  if (!e.id.empty()) j["id"] = e.id;
  if (!e.scan_format.empty()) {
    j["format"] = e.scan_format;
    j["offset"] = {e.offset.x(), e.offset.y(), e.offset.z()};
  }
  j["descriptors"] = e.d;
  return j;
}

struct Options {
  std::vector<std::string> inputs;
  bool json = false;
  std::string output;
  int threads = 0;
};

void run(const Options& opt) {
  std::vector<std::string> files;
  try {
    files = io::expand_inputs(opt.inputs);
  } catch (const io::ScanError& e) {
    throw Exit(BadInput, e.what());
  }
  if (!opt.output.empty()) check_output_not_input(opt.output, files);
  std::vector<Outcome> outcomes(files.size());
  // Grains are independent: describe them in parallel, report in input order.
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t nthreads =
      std::min<std::size_t>(files.size(), opt.threads > 0 ? static_cast<std::size_t>(opt.threads) : hw);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i; (i = next.fetch_add(1)) < files.size();) outcomes[i] = describe_file(files[i]);
  };
  {
    std::vector<std::jthread> pool;
    for (std::size_t t = 1; t < nthreads; ++t) pool.emplace_back(worker);
    worker();
  }
  std::size_t failed = 0;
  nlohmann::json grains = nlohmann::json::array(), failures = nlohmann::json::array();
  std::ostringstream human;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const Outcome& o = outcomes[i];
    if (!o.error.empty()) {
      ++failed;
      std::cerr << "grains describe: " << o.error << "\n";
      failures.push_back({{"file", files[i]}, {"error", o.error}});
      continue;
    }
    for (const Entry& e : o.entries) {
      if (opt.json)
        grains.push_back(entry_json(e));
      else
        print_human(human, e);
    }
  }
  std::string text;
  if (opt.json) {
    const nlohmann::json doc = {{"format", "grains-descriptors"}, {"version", 1}, {"grains", grains}, {"failures", failures}};
    text = doc.dump(2) + "\n";
  } else {
    text = human.str();
  }
  // A command whose every input failed has no result: an existing output stays as it was.
  if (failed == files.size())
    throw Exit(BadInput, "all " + std::to_string(failed) + " input(s) failed" +
                             (opt.output.empty() ? "" : "; " + opt.output + " not written"));
  if (opt.output.empty())
    std::cout << text << std::flush;
  else
    write_file_atomically(opt.output, text);
  if (failed)
    throw Exit(PartialFailure, std::to_string(failed) + " of " + std::to_string(files.size()) + " inputs failed");
}

void setup(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  app.add_option("INPUT", opt->inputs,
                 "scan files (.ply .pcd .stl .obj .off .xyz .csv .txt .pts), directories, globs, or LIBRARY.json")
      ->required();
  app.add_flag("--json", opt->json, "write JSON (undefined descriptors are null, with the reason)");
  app.add_option("-o,--output", opt->output, "write to this file (atomically) instead of standard output");
  app.add_option("--threads", opt->threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  app.callback([opt] { run(*opt); });
}

const Registrar reg("describe", "morphology descriptors of scans or of a particle library's shapes", &setup);

}  // namespace
}  // namespace grains::cli
