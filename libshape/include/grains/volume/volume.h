// Labelled CT volumes: a 3-D image whose every voxel holds the id of its grain (0, or the
// configured background, for pores), as segmentation tools export them. Readers and writers
// for raw (with or without the small grains-raw header), NRRD (raw or gzip), VTK image data
// (.vti), multi-page TIFF and folders of TIFF slices. Format details and every error: docs/ct.md.
// libtiff, zlib and VTK stay private to this module.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::volume {

// Thrown for unreadable, damaged or unsupported volumes; what() names the file, the key or
// byte offset, the value and what is wrong. The CLI maps it to exit code 2.
class VolumeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class VolumeFormat { Unknown, Raw, Nrrd, Vti, Tiff, TiffFolder };
// By extension (.raw .nrrd .nhdr .vti .tif .tiff; a directory is a TIFF folder).
VolumeFormat format_of(const std::string& path);
const char* to_string(VolumeFormat f);

// Voxel sample types the readers accept (labels are non-negative integers below 2^32).
enum class SampleType { U8, U16, U32, I8, I16, I32 };
const char* to_string(SampleType t);
int bytes_of(SampleType t);
// "uint8"/"uchar"/"unsigned char", "uint16"/"ushort", "uint32"/"uint", "int8", "int16", "int32".
std::optional<SampleType> parse_sample_type(const std::string& s);

struct LabelVolume {
  std::array<std::int64_t, 3> dims{0, 0, 0};  // nx, ny, nz; x varies fastest in `labels`
  Vec3 spacing{1, 1, 1};                      // voxel size (physical units per voxel)
  Vec3 origin{0, 0, 0};                       // physical position of voxel (0,0,0)'s centre
  std::vector<std::uint32_t> labels;
  std::string path;                           // file it was read from (for messages)
  SampleType file_type = SampleType::U32;     // sample type in the file

  std::int64_t voxels() const { return dims[0] * dims[1] * dims[2]; }
  std::int64_t index(std::int64_t i, std::int64_t j, std::int64_t k) const {
    return i + dims[0] * (j + dims[1] * k);
  }
  std::uint32_t at(std::int64_t i, std::int64_t j, std::int64_t k) const { return labels[index(i, j, k)]; }
  // Physical position of a voxel centre.
  Vec3 position(double i, double j, double k) const {
    return origin + Vec3(i * spacing.x(), j * spacing.y(), k * spacing.z());
  }
  // Allocates dims, all voxels `fill`. Throws VolumeError for a non-positive dimension.
  void resize(const std::array<std::int64_t, 3>& d, std::uint32_t fill = 0);
};

enum class ByteOrder { Little, Big };

struct ReadOptions {
  // Override what the file says (or supply what it lacks).
  std::optional<Vec3> spacing, origin;
  // Headerless raw only: the layout the file does not carry.
  std::optional<std::array<std::int64_t, 3>> raw_dims;
  std::optional<SampleType> raw_type;
  ByteOrder raw_byte_order = ByteOrder::Little;
  std::int64_t raw_offset = 0;  // bytes to skip before the samples
};

// Reads any supported format (by format_of). Negative labels and spacings <= 0 are errors.
LabelVolume read_volume(const std::string& path, const ReadOptions& options = {});

// A volume read one z slice at a time, for volumes too large to hold whole (grains ct): it
// holds one slice's decoding buffers. raw, NRRD (raw or gzip) and TIFF stream from the file;
// VTI is read whole by VTK and then handed out a slice at a time. read_volume is this reader's
// slices stacked, so both give the same labels and the same errors.
class SliceReader {
 public:
  virtual ~SliceReader() = default;
  // dims, spacing, origin (the options applied), path and file_type; `labels` stays empty.
  const LabelVolume& header() const { return header_; }
  // Decodes the next slice (z = 0, 1, ...) into out[0 .. nx*ny), x fastest. Throws VolumeError
  // for damaged data, naming the file and where, as read_volume does.
  virtual void read_slice(std::uint32_t* out) = 0;

 protected:
  LabelVolume header_;
};
// Opens `path` (any supported format) for reading slice by slice; the header is checked here.
std::unique_ptr<SliceReader> open_volume(const std::string& path, const ReadOptions& options = {});

struct WriteOptions {
  SampleType type = SampleType::U16;  // must hold the largest label
  ByteOrder byte_order = ByteOrder::Little;  // raw and NRRD
  bool gzip = false;                  // NRRD encoding
  bool raw_header = true;             // raw: write the grains-raw header
};
// Writes atomically (a temporary beside the target, renamed; a TIFF folder is written as a
// temporary folder and renamed). Throws VolumeError if a label does not fit `type` or the
// file cannot be written; an existing target is left untouched on failure.
void write_volume(const LabelVolume& v, const std::string& path, VolumeFormat format, const WriteOptions& options = {});

}  // namespace grains::volume
