// Readers and writers of labelled volumes: round trips through every format and sample type,
// and damaged files (truncated, wrong sizes, unsupported types) rejected with the file, the
// key or offset and the value named.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <tuple>

#include "grains/volume/volume.h"

namespace fs = std::filesystem;
using namespace grains;
using namespace grains::volume;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::path(GRAINS_BINARY_DIR) / "test_scratch" / "volume_io";
  fs::create_directories(d);
  const fs::path p = d / name;
  fs::remove_all(p);
  return p;
}

LabelVolume pattern(std::uint32_t max_label, std::array<std::int64_t, 3> dims = {7, 5, 4}) {
  LabelVolume v;
  v.resize(dims);
  v.spacing = {0.5, 0.25, 0.75};
  v.origin = {-1.5, 2.0, 10.25};
  std::mt19937 rng(7);
  for (auto& l : v.labels) l = static_cast<std::uint32_t>(rng() % (max_label + 1));
  v.labels[3] = max_label;
  return v;
}

void expect_same(const LabelVolume& a, const LabelVolume& b, bool geometry = true) {
  EXPECT_EQ(a.dims, b.dims);
  EXPECT_EQ(a.labels, b.labels);
  if (geometry) {
    EXPECT_NEAR((a.spacing - b.spacing).norm(), 0, 1e-12);
    EXPECT_NEAR((a.origin - b.origin).norm(), 0, 1e-12);
  }
}

std::string error_of(const std::string& path, const ReadOptions& o = {}) {
  try {
    read_volume(path, o);
  } catch (const VolumeError& e) {
    return e.what();
  }
  return "";
}

void truncate_file(const fs::path& p, std::uintmax_t keep) { fs::resize_file(p, keep); }

void write_text(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

}  // namespace

TEST(VolumeIo, RoundTripEveryFormatAndType) {
  const std::vector<std::pair<SampleType, std::uint32_t>> types = {
      {SampleType::U8, 255}, {SampleType::U16, 65535}, {SampleType::U32, 4000000000u},
      {SampleType::I16, 32767}, {SampleType::I32, 70000}};
  const std::vector<std::pair<VolumeFormat, std::string>> formats = {{VolumeFormat::Raw, ".raw"},
                                                                     {VolumeFormat::Nrrd, ".nrrd"},
                                                                     {VolumeFormat::Vti, ".vti"},
                                                                     {VolumeFormat::Tiff, ".tif"},
                                                                     {VolumeFormat::TiffFolder, "_slices"}};
  for (const auto& [fmt, ext] : formats) {
    for (const auto& [type, max] : types) {
      for (int variant = 0; variant < 2; ++variant) {
        SCOPED_TRACE(std::string(to_string(fmt)) + " " + to_string(type) + " variant " + std::to_string(variant));
        const LabelVolume v = pattern(max);
        WriteOptions o;
        o.type = type;
        o.gzip = variant == 1;
        o.byte_order = variant == 1 ? ByteOrder::Big : ByteOrder::Little;
        const fs::path p = scratch(std::string("rt_") + to_string(type) + "_" + std::to_string(variant) + ext);
        write_volume(v, p.string(), fmt, o);
        const LabelVolume r = read_volume(p.string());
        EXPECT_EQ(r.file_type, type);
        // TIFF keeps the exact voxel size in grains' own description line.
        expect_same(v, r);
      }
    }
  }
}

TEST(VolumeIo, OptionsOverrideGeometryAndHeaderlessRaw) {
  const LabelVolume v = pattern(1000);
  WriteOptions o;
  o.type = SampleType::U16;
  o.raw_header = false;
  o.byte_order = ByteOrder::Big;
  const fs::path p = scratch("plain.raw");
  write_volume(v, p.string(), VolumeFormat::Raw, o);
  EXPECT_NE(error_of(p.string()).find("--raw-dims"), std::string::npos) << error_of(p.string());
  ReadOptions ro;
  ro.raw_dims = v.dims;
  ro.raw_type = SampleType::U16;
  ro.raw_byte_order = ByteOrder::Big;
  ro.spacing = Vec3(2, 2, 2);
  ro.origin = Vec3(1, 1, 1);
  const LabelVolume r = read_volume(p.string(), ro);
  expect_same(v, r, false);
  EXPECT_EQ(r.spacing, Vec3(2, 2, 2));
  EXPECT_EQ(r.origin, Vec3(1, 1, 1));
  // Wrong dimensions for the file's size.
  ro.raw_dims = std::array<std::int64_t, 3>{7, 5, 5};
  const std::string e = error_of(p.string(), ro);
  EXPECT_NE(e.find(p.string()), std::string::npos) << e;
  EXPECT_NE(e.find("truncated"), std::string::npos) << e;
  ro.raw_dims = std::array<std::int64_t, 3>{7, 5, 3};
  EXPECT_NE(error_of(p.string(), ro).find("size mismatch"), std::string::npos);
}

TEST(VolumeIo, DamagedFilesNameFileKeyAndValue) {
  const LabelVolume v = pattern(300);
  WriteOptions o;
  o.type = SampleType::U16;
  for (const std::string ext : {".raw", ".nrrd", ".vti", ".tif"}) {
    SCOPED_TRACE(ext);
    const fs::path p = scratch("trunc" + ext);
    write_volume(v, p.string(), format_of(p.string()), o);
    truncate_file(p, fs::file_size(p) / 2);
    const std::string e = error_of(p.string());
    EXPECT_NE(e.find(p.string()), std::string::npos) << e;
    EXPECT_FALSE(e.empty());
  }
  {
    o.gzip = true;
    const fs::path p = scratch("trunc_gz.nrrd");
    write_volume(v, p.string(), VolumeFormat::Nrrd, o);
    truncate_file(p, fs::file_size(p) - 30);
    const std::string e = error_of(p.string());
    EXPECT_NE(e.find("truncated gzip"), std::string::npos) << e;
    o.gzip = false;
  }
  {
    const fs::path p = scratch("float.nrrd");
    write_text(p, "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 2 2\nendian: little\nencoding: raw\n\n" +
                      std::string(32, '\0'));
    const std::string e = error_of(p.string());
    EXPECT_NE(e.find("float.nrrd:2"), std::string::npos) << e;
    EXPECT_NE(e.find("\"float\""), std::string::npos) << e;
  }
  {
    const fs::path p = scratch("dims.nrrd");
    write_text(p, "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 0\nencoding: raw\n\n");
    const std::string e = error_of(p.string());
    EXPECT_NE(e.find("dims.nrrd:4"), std::string::npos) << e;
    EXPECT_NE(e.find("sizes"), std::string::npos) << e;
  }
  {
    const fs::path p = scratch("neg.raw");
    write_text(p, "grains-raw 1\ndims 2 1 1\ntype int16\nend\n" + std::string("\x01\x00\xff\xff", 4));
    const std::string e = error_of(p.string());
    EXPECT_NE(e.find("byte offset 41"), std::string::npos) << e;
    EXPECT_NE(e.find("label -1"), std::string::npos) << e;
  }
  {
    const fs::path p = scratch("key.raw");
    write_text(p, "grains-raw 1\ndims 2 1 1\ntype uint8\nvoxel 1\nend\n\x01\x02");
    const std::string e = error_of(p.string());
    EXPECT_NE(e.find("key.raw:4"), std::string::npos) << e;
    EXPECT_NE(e.find("\"voxel\""), std::string::npos) << e;
  }
  {
    const fs::path p = scratch("notatiff.tif");
    write_text(p, "hello");
    EXPECT_NE(error_of(p.string()).find("notatiff.tif"), std::string::npos);
  }
  EXPECT_NE(error_of(scratch("nothing.nrrd").string()).find("no such file"), std::string::npos);
  EXPECT_NE(error_of(scratch("x.mha").string()).find("no such file"), std::string::npos);
}

TEST(VolumeIo, LargeVolumesStreamInChunks) {
  // More samples than one read chunk (4 Mi): raw and gzip NRRD are decoded chunk by chunk.
  LabelVolume v = pattern(250, {210, 150, 140});
  for (const auto& [fmt, ext, gz] : {std::tuple{VolumeFormat::Raw, ".raw", false},
                                     std::tuple{VolumeFormat::Nrrd, ".nrrd", true}}) {
    WriteOptions o;
    o.type = SampleType::U8;
    o.gzip = gz;
    const fs::path p = scratch(std::string("large") + ext);
    write_volume(v, p.string(), fmt, o);
    EXPECT_EQ(read_volume(p.string()).labels, v.labels) << ext;
  }
}

TEST(VolumeIo, GzipCorruptOrLonger) {
  const LabelVolume v = pattern(300);
  WriteOptions o;
  o.gzip = true;
  const fs::path p = scratch("gz.nrrd");
  write_volume(v, p.string(), VolumeFormat::Nrrd, o);
  std::string text;
  {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  // Sizes smaller than the data: more samples than the header gives.
  {
    std::string t = text;
    const auto at = t.find("sizes: 7 5 4");
    ASSERT_NE(at, std::string::npos);
    t.replace(at, 12, "sizes: 7 5 3");
    const fs::path q = scratch("gz_long.nrrd");
    write_text(q, t);
    const std::string e = error_of(q.string());
    EXPECT_NE(e.find("size mismatch"), std::string::npos) << e;
  }
  // Garbage in the deflate stream.
  {
    std::string t = text;
    const auto data = t.find("\n\n") + 2;
    for (std::size_t i = data + 12; i < data + 40 && i < t.size(); ++i) t[i] = static_cast<char>(t[i] ^ 0x5a);
    const fs::path q = scratch("gz_bad.nrrd");
    write_text(q, t);
    const std::string e = error_of(q.string());
    EXPECT_NE(e.find("gz_bad.nrrd"), std::string::npos) << e;
    EXPECT_TRUE(e.find("corrupt") != std::string::npos || e.find("truncated") != std::string::npos) << e;
  }
}

TEST(VolumeIo, NrrdDetachedHeader) {
  // A .nhdr naming its samples in a "data file" beside it, big-endian int16, spacings.
  const fs::path dir = scratch("nhdr");
  fs::create_directories(dir);
  {
    std::ofstream d(dir / "samples.raw", std::ios::binary);
    const unsigned char bytes[] = {0, 1, 0, 2, 1, 0, 0, 0};
    d.write(reinterpret_cast<const char*>(bytes), sizeof bytes);
  }
  write_text(dir / "v.nhdr", "NRRD0005\n# a comment\ntype: short\ndimension: 3\nsizes: 2 2 1\nendian: big\n"
                             "encoding: raw\nspacings: 0.5 0.5 2\nkinds: domain domain domain\ndata file: samples.raw\n");
  const LabelVolume v = read_volume((dir / "v.nhdr").string());
  EXPECT_EQ(v.labels, (std::vector<std::uint32_t>{1, 2, 256, 0}));
  EXPECT_EQ(v.spacing, Vec3(0.5, 0.5, 2));
  fs::resize_file(dir / "samples.raw", 6);
  const std::string e = error_of((dir / "v.nhdr").string());
  EXPECT_NE(e.find("samples.raw: truncated"), std::string::npos) << e;
}

TEST(VolumeIo, FolderSlicesMustAgree) {
  const LabelVolume v = pattern(9);
  WriteOptions o;
  o.type = SampleType::U8;
  const fs::path d = scratch("slices_bad");
  write_volume(v, d.string() + "/", VolumeFormat::TiffFolder, o);  // "DIR/" names DIR
  EXPECT_EQ(read_volume(d.string()).labels, v.labels);
  write_volume(v, d.string(), VolumeFormat::TiffFolder, o);  // over an existing folder
  LabelVolume small = pattern(9, {6, 5, 1});
  write_volume(small, (d / "slice_9999.tif").string(), VolumeFormat::Tiff, o);
  const std::string e = error_of(d.string());
  EXPECT_NE(e.find("slice_9999.tif"), std::string::npos) << e;
  EXPECT_NE(e.find("6x5 differs"), std::string::npos) << e;
}

TEST(VolumeIo, FailedWriteLeavesTheOldFile) {
  const fs::path p = scratch("keep.nrrd");
  write_volume(pattern(100), p.string(), VolumeFormat::Nrrd, {});
  const auto size = fs::file_size(p);
  WriteOptions o;
  o.type = SampleType::U8;
  EXPECT_THROW(write_volume(pattern(1000), p.string(), VolumeFormat::Nrrd, o), VolumeError);
  EXPECT_EQ(fs::file_size(p), size);
  EXPECT_EQ(read_volume(p.string()).labels, pattern(100).labels);
  for (const auto& e : fs::directory_iterator(p.parent_path()))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
}
