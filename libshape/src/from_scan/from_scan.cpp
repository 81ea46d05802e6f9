#include "grains/from_scan/from_scan.h"

#include <filesystem>
#include <optional>

#include "grains/io/scan.h"
#include "grains/morphology/descriptors.h"

namespace grains::library {

std::string id_from_path(const std::string& path) { return std::filesystem::path(path).stem().string(); }

Particle particle_from_scan_file(const std::string& path, const std::string& id, const fit::FitOptions& options) {
  return particle_from_scan(io::read_scan(path), id, path, options);
}

Particle particle_from_scan(const io::Scan& scan, const std::string& id, const std::string& path,
                            const fit::FitOptions& options) {
  // Descriptors of the scan (its mesh, or the hull of a cloud) first: the fit reuses their
  // hull volume (its reference volume for a cloud) instead of computing the hull again.
  nlohmann::json desc = nlohmann::json::object();
  std::optional<morphology::Descriptors> ds;
  std::string ds_error;
  try {
    ds = morphology::describe_scan(scan);
  } catch (const std::exception& e) {
    ds_error = e.what();
  }
  fit::FitResult f;
  try {
    f = fit::fit_scan(scan, options, ds ? ds->hull_volume : std::nullopt);
  } catch (const fit::ImplausibleFit& e) {
    throw fit::ImplausibleFit(path + ": " + e.what(), e.result);
  } catch (const fit::FitError& e) {
    throw fit::FitError(path + ": " + e.what());
  }
  for (const auto& n : scan.notes) f.report.notes.push_back("scan: " + n);
  if (ds) {
    if (ds->hull_volume) f.report.hull_volume = *ds->hull_volume;
    desc["scan"] = *ds;
  } else {
    f.report.notes.push_back("scan descriptors unavailable: " + ds_error);
  }
  desc["fitted"] = morphology::describe_shape(f.shape, 32);
  Particle p = particle_from_fit(id, path, f);
  p.descriptors = std::move(desc);
  return p;
}

}  // namespace grains::library
