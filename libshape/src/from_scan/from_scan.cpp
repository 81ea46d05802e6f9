#include "grains/from_scan/from_scan.h"

#include <filesystem>

#include "grains/io/scan.h"
#include "grains/morphology/descriptors.h"

namespace grains::library {

std::string id_from_path(const std::string& path) { return std::filesystem::path(path).stem().string(); }

Particle particle_from_scan_file(const std::string& path, const std::string& id, const fit::FitOptions& options) {
  return particle_from_scan(io::read_scan(path), id, path, options);
}

Particle particle_from_scan(const io::Scan& scan, const std::string& id, const std::string& path,
                            const fit::FitOptions& options) {
  fit::FitResult f;
  try {
    f = fit::fit_scan(scan, options);
  } catch (const fit::FitError& e) {
    throw fit::FitError(path + ": " + e.what());
  }
  for (const auto& n : scan.notes) f.report.notes.push_back("scan: " + n);
  // Descriptors of the scan (its mesh, or the hull of a cloud) and of the fitted shape; the
  // scan's hull volume completes the fit report's volume comparison.
  nlohmann::json desc = nlohmann::json::object();
  try {
    const morphology::Descriptors ds = morphology::describe_scan(scan);
    if (ds.hull_volume) f.report.hull_volume = *ds.hull_volume;
    desc["scan"] = ds;
  } catch (const std::exception& e) {
    f.report.notes.push_back(std::string("scan descriptors unavailable: ") + e.what());
  }
  desc["fitted"] = morphology::describe_shape(f.shape, 32);
  Particle p = particle_from_fit(id, path, f);
  p.descriptors = std::move(desc);
  return p;
}

}  // namespace grains::library
