// PCD through PCL. The cloud is read as a PCLPointCloud2 (raw bytes plus a field table) and
// each of x, y, z is decoded by its declared type and count: converting straight to
// pcl::PointXYZ copies bytes assuming float, so a FLOAT64 field would come back as garbage,
// the same silent-corruption trap as PCL's PLY reader with `property double`.
// This is the only io file that includes PCL.
#include <cstdint>
#include <cstring>
#include <string>

#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include "readers.h"

namespace grains::io::detail {
namespace {

double decode(const std::uint8_t* p, std::uint8_t type) {
  using F = pcl::PCLPointField;
  switch (type) {
    case F::INT8: { std::int8_t v; std::memcpy(&v, p, sizeof v); return v; }
    case F::UINT8: { std::uint8_t v; std::memcpy(&v, p, sizeof v); return v; }
    case F::INT16: { std::int16_t v; std::memcpy(&v, p, sizeof v); return v; }
    case F::UINT16: { std::uint16_t v; std::memcpy(&v, p, sizeof v); return v; }
    case F::INT32: { std::int32_t v; std::memcpy(&v, p, sizeof v); return v; }
    case F::UINT32: { std::uint32_t v; std::memcpy(&v, p, sizeof v); return v; }
    case F::FLOAT32: { float v; std::memcpy(&v, p, sizeof v); return v; }
    case F::FLOAT64: { double v; std::memcpy(&v, p, sizeof v); return v; }
    default: return 0;  // rejected before decoding
  }
}

std::size_t type_size(std::uint8_t type) {
  using F = pcl::PCLPointField;
  switch (type) {
    case F::INT8: case F::UINT8: return 1;
    case F::INT16: case F::UINT16: return 2;
    case F::INT32: case F::UINT32: case F::FLOAT32: return 4;
    case F::FLOAT64: return 8;
    default: return 0;
  }
}

}  // namespace

namespace {

RawScan read_pcd_unguarded(const std::string& path);

}  // namespace

// PCL's parser throws std::out_of_range and others on malformed headers (found by fuzzing):
// any exception from it is a file it cannot parse.
RawScan read_pcd(const std::string& path) {
  try {
    return read_pcd_unguarded(path);
  } catch (const ScanError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw ScanError(path + ": cannot parse as PCD (its header asks for more memory than there is)");
  } catch (const std::exception& e) {
    throw ScanError(path + ": cannot parse as PCD (malformed header: " + e.what() + ")");
  }
}

namespace {

RawScan read_pcd_unguarded(const std::string& path) {
  pcl::PCLPointCloud2 cloud;
  pcl::PCDReader reader;
  // PCL 1.13's read() dereferences a header it failed to parse (it segfaults on a text file
  // that is not PCD), so the header is parsed and checked on its own first.
  {
    pcl::PCLPointCloud2 header;
    Eigen::Vector4f origin;
    Eigen::Quaternionf orientation;
    int version = 0, data_type = 0;
    unsigned int data_idx = 0;
    if (reader.readHeader(path, header, origin, orientation, version, data_type, data_idx) < 0 ||
        header.fields.empty())
      throw ScanError(path + ": cannot parse as PCD (malformed header)");
    if (static_cast<std::size_t>(header.width) * header.height == 0)
      throw ScanError(path + ": PCD header declares no points");
  }
  if (reader.read(path, cloud) < 0)
    throw ScanError(path + ": cannot parse as PCD (malformed header or truncated data)");
  const pcl::PCLPointField* fields[3] = {nullptr, nullptr, nullptr};
  const char* names[3] = {"x", "y", "z"};
  for (const auto& f : cloud.fields)
    for (int k = 0; k < 3; ++k)
      if (f.name == names[k]) fields[k] = &f;
  for (int k = 0; k < 3; ++k) {
    if (!fields[k]) throw ScanError(path + ": PCD has no '" + names[k] + "' field");
    if (type_size(fields[k]->datatype) == 0)
      throw ScanError(path + ": PCD field '" + names[k] + "' has an unknown data type");
  }
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  const bool organised = cloud.height > 1;
  std::size_t skipped = 0;
  RawScan raw;
  raw.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    // Organised clouds keep rows padded to row_step; index by row and column.
    const std::size_t row = cloud.width ? i / cloud.width : 0, col = cloud.width ? i % cloud.width : 0;
    const std::size_t base = row * cloud.row_step + col * cloud.point_step;
    Vec3 p;
    for (int k = 0; k < 3; ++k) {
      const std::size_t at = base + fields[k]->offset;
      if (at + type_size(fields[k]->datatype) > cloud.data.size())
        throw ScanError(path + ": PCD data is shorter than its header declares");
      p[k] = decode(cloud.data.data() + at, fields[k]->datatype);
    }
    // An organised (image-like) cloud marks pixels without a return by NaN: that is the
    // format's convention, not corruption, so those are skipped; anywhere else a
    // non-finite point is an error reported by the common checks.
    if (organised && !p.allFinite()) {
      ++skipped;
      continue;
    }
    raw.points.push_back(p);
  }
  if (skipped)
    raw.notes.push_back("organised PCD: skipped " + std::to_string(skipped) + " NaN (no-return) points");
  return raw;
}

}  // namespace

}  // namespace grains::io::detail
