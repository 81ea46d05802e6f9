#include "grains/library/from_scan.h"

#include <filesystem>

#include "grains/io/scan.h"

namespace grains::library {

std::string id_from_path(const std::string& path) { return std::filesystem::path(path).stem().string(); }

Particle particle_from_scan_file(const std::string& path, const std::string& id, const fit::FitOptions& options) {
  const io::Scan scan = io::read_scan(path);
  fit::FitResult f;
  try {
    f = fit::fit_scan(scan, options);
  } catch (const fit::FitError& e) {
    throw fit::FitError(path + ": " + e.what());
  }
  for (const auto& n : scan.notes) f.report.notes.push_back("scan: " + n);
  return particle_from_fit(id, path, f);
}

}  // namespace grains::library
