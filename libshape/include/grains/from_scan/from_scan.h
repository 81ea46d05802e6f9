// From scan files to library particles: read, fit, describe. The one place that joins the
// io, fit and morphology modules, so that the CLI and the tests share it.
#pragma once

#include <string>

#include "grains/fit/fit.h"
#include "grains/library/library.h"

namespace grains::io {
struct Scan;
}

namespace grains::library {

// Reads `path` (any format read_scan knows), fits it and returns the particle with id `id`,
// pose in the file's frame, fit report (scan notes appended) and descriptors. Throws
// io::ScanError or fit::FitError naming the file.
Particle particle_from_scan_file(const std::string& path, const std::string& id, const fit::FitOptions& options);

// The same for a scan already in memory (e.g. a grain's surface from a CT volume): `source`
// is recorded as the particle's source and names it in errors.
Particle particle_from_scan(const io::Scan& scan, const std::string& id, const std::string& source,
                            const fit::FitOptions& options);

// A library id from a file path: the file name without its extension.
std::string id_from_path(const std::string& path);

}  // namespace grains::library
