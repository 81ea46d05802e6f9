// Helpers shared by the volume readers and writers (private to the module).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "grains/volume/volume.h"

namespace grains::volume::detail {

ByteOrder host_order();
[[noreturn]] void fail(const std::string& path, const std::string& what);

// Decodes `count` samples of `type` in `order` from `bytes` into out[0, count). A negative
// signed sample is an error naming the file, its byte offset (data_offset + its position),
// its voxel index (first + its position) and value.
void decode_samples(const unsigned char* bytes, std::int64_t count, SampleType type, ByteOrder order,
                    std::uint32_t* out, const std::string& path, std::int64_t data_offset, std::int64_t first);
// Encodes v.labels as `type` in `order`; throws VolumeError naming the first label that
// does not fit.
std::string encode_samples(const LabelVolume& v, SampleType type, ByteOrder order, const std::string& path);

// Checks what every reader must deliver: positive dims, positive finite spacing, finite
// origin; applies the option overrides.
void finish(LabelVolume& v, const ReadOptions& o);

// A temporary name beside `target` (same folder, so rename is atomic).
std::filesystem::path temp_beside(const std::filesystem::path& target);
// Renames tmp onto target (removing tmp and throwing VolumeError naming target on failure).
void commit(const std::filesystem::path& tmp, const std::filesystem::path& target);
// Writes bytes to path atomically.
void write_bytes_atomically(const std::string& path, const std::string& bytes);

// The TIFF readers check their header (detail::finish with `o`) before returning.
std::unique_ptr<SliceReader> open_tiff(const std::string& path, const ReadOptions& o);
std::unique_ptr<SliceReader> open_tiff_folder(const std::string& dir, const ReadOptions& o);
void write_tiff(const LabelVolume& v, const std::string& path, const WriteOptions& o);
void write_tiff_folder(const LabelVolume& v, const std::string& dir, const WriteOptions& o);
LabelVolume read_vti(const std::string& path);
void write_vti(const LabelVolume& v, const std::string& path, const WriteOptions& o);

}  // namespace grains::volume::detail
