// Multi-page TIFF and folders of TIFF slices (libtiff). One page = one z slice; 8/16/32-bit
// unsigned or signed integer grey samples, one sample per pixel, strips (any compression
// libtiff decodes). Voxel size: ImageJ's description ("spacing=" for z, XResolution and
// YResolution as pixels per unit for x and y) when present; grains adds "origin=x,y,z".
#include <tiffio.h>
#include <unistd.h>

#include <cstdarg>
#include <cstdio>
#include <memory>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <sstream>

#include "detail.h"

namespace grains::volume::detail {
namespace {

namespace fs = std::filesystem;

// libtiff reports through global handlers; the last message is kept per thread and added to
// the error that follows it, instead of being printed.
thread_local std::string g_tiff_message;

void on_tiff_message(const char* module, const char* fmt, va_list ap) {
  char buf[512];
  std::vsnprintf(buf, sizeof buf, fmt, ap);
  g_tiff_message = std::string(module ? module : "") + (module ? ": " : "") + buf;
}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    TIFFSetErrorHandler(on_tiff_message);
    TIFFSetWarningHandler(nullptr);
  });
}

struct TiffCloser {
  void operator()(TIFF* t) const { if (t) TIFFClose(t); }
};
using TiffPtr = std::unique_ptr<TIFF, TiffCloser>;

std::string with_libtiff(const std::string& what) {
  std::string m = what;
  if (!g_tiff_message.empty()) m += " (libtiff: " + g_tiff_message + ")";
  g_tiff_message.clear();
  return m;
}

struct PageInfo {
  std::uint32_t width = 0, height = 0;
  SampleType type = SampleType::U8;
};

PageInfo page_info(TIFF* t, const std::string& where) {
  PageInfo p;
  std::uint16_t bps = 0, spp = 1, fmt = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG;
  if (!TIFFGetField(t, TIFFTAG_IMAGEWIDTH, &p.width) || !TIFFGetField(t, TIFFTAG_IMAGELENGTH, &p.height))
    fail(where, with_libtiff("tag ImageWidth/ImageLength missing"));
  if (!TIFFGetFieldDefaulted(t, TIFFTAG_BITSPERSAMPLE, &bps)) bps = 1;
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(t, TIFFTAG_SAMPLEFORMAT, &fmt);
  TIFFGetFieldDefaulted(t, TIFFTAG_PLANARCONFIG, &planar);
  if (spp != 1) fail(where, "tag SamplesPerPixel: value " + std::to_string(spp) + " (a label image has 1 sample per pixel)");
  if (TIFFIsTiled(t)) fail(where, "tiled TIFF pages are not supported (write strips)");
  if (fmt != SAMPLEFORMAT_UINT && fmt != SAMPLEFORMAT_INT)
    fail(where, "tag SampleFormat: value " + std::to_string(fmt) + " (labels need integer samples; 3 = float is not a label image)");
  const bool s = fmt == SAMPLEFORMAT_INT;
  if (bps == 8) p.type = s ? SampleType::I8 : SampleType::U8;
  else if (bps == 16) p.type = s ? SampleType::I16 : SampleType::U16;
  else if (bps == 32) p.type = s ? SampleType::I32 : SampleType::U32;
  else fail(where, "tag BitsPerSample: value " + std::to_string(bps) + " is not supported (8, 16 or 32)");
  return p;
}

// Reads the current page into out (width x height labels, x fastest).
void read_page(TIFF* t, const PageInfo& p, std::uint32_t* out, const std::string& where) {
  const tmsize_t line = TIFFScanlineSize(t);
  const int nb = bytes_of(p.type);
  if (line < static_cast<tmsize_t>(p.width) * nb) fail(where, with_libtiff("scanline size " + std::to_string(line) + " too small"));
  std::vector<unsigned char> buf(static_cast<std::size_t>(line));
  for (std::uint32_t y = 0; y < p.height; ++y) {
    if (TIFFReadScanline(t, buf.data(), y, 0) < 0)
      fail(where, with_libtiff("row " + std::to_string(y) + " cannot be read (truncated or damaged file)"));
    // libtiff hands samples in the host's byte order.
    const std::int64_t x0 = static_cast<std::int64_t>(y) * p.width;
    decode_samples(buf.data(), p.width, p.type, host_order(), out + x0, where, static_cast<std::int64_t>(y) * line, x0);
  }
}

// ImageJ's description: "ImageJ=...\nspacing=0.5\n..."; grains adds "origin=x,y,z".
// Returns the page count the description declares (images=N), or 0.
std::int64_t read_geometry(TIFF* t, LabelVolume& v) {
  char* desc = nullptr;
  if (!TIFFGetField(t, TIFFTAG_IMAGEDESCRIPTION, &desc) || !desc) return 0;
  const std::string d(desc);
  if (d.rfind("ImageJ=", 0) != 0) return 0;
  std::int64_t images = 0;
  float xr = 0, yr = 0;
  if (TIFFGetField(t, TIFFTAG_XRESOLUTION, &xr) && xr > 0) v.spacing.x() = 1.0 / xr;
  if (TIFFGetField(t, TIFFTAG_YRESOLUTION, &yr) && yr > 0) v.spacing.y() = 1.0 / yr;
  std::istringstream ss(d);
  std::string line;
  while (std::getline(ss, line)) {
    if (line.rfind("images=", 0) == 0) {
      images = std::strtoll(line.c_str() + 7, nullptr, 10);
    } else if (line.rfind("spacing=", 0) == 0) {
      v.spacing.z() = std::strtod(line.c_str() + 8, nullptr);
    } else if (line.rfind("origin=", 0) == 0) {
      std::string s = line.substr(7);
      std::replace(s.begin(), s.end(), ',', ' ');
      std::istringstream os(s);
      double x, y, z;
      if (os >> x >> y >> z) v.origin = {x, y, z};
    } else if (line.rfind("grains_spacing=", 0) == 0) {
      // Exact voxel size (XResolution is a float rational and loses digits).
      std::string s = line.substr(15);
      std::replace(s.begin(), s.end(), ',', ' ');
      std::istringstream os(s);
      double x, y, z;
      if (os >> x >> y >> z) v.spacing = {x, y, z};
    }
  }
  return images;
}

TiffPtr open_read(const std::string& path) {
  install_handlers();
  g_tiff_message.clear();
  TiffPtr t(TIFFOpen(path.c_str(), "r"));
  if (!t) fail(path, with_libtiff("offset 0: cannot be opened as TIFF"));
  return t;
}

void write_pages(TIFF* t, const LabelVolume& v, std::int64_t z0, std::int64_t z1, const WriteOptions& o,
                 const std::string& path) {
  const std::int64_t nz = z1 - z0;
  const int nb = bytes_of(o.type);
  const bool s = o.type == SampleType::I8 || o.type == SampleType::I16 || o.type == SampleType::I32;
  std::ostringstream desc;
  desc.precision(17);
  desc << "ImageJ=1.11a\nimages=" << nz << "\nslices=" << nz << "\nspacing=" << v.spacing.z() << "\norigin="
       << v.origin.x() << "," << v.origin.y() << "," << v.origin.z() << "\ngrains_spacing=" << v.spacing.x() << ","
       << v.spacing.y() << "," << v.spacing.z() << "\n";
  const std::string d = desc.str();
  LabelVolume slice;
  slice.dims = {v.dims[0], v.dims[1], 1};
  slice.labels.resize(static_cast<std::size_t>(v.dims[0] * v.dims[1]));
  const ByteOrder host = host_order();
  for (std::int64_t z = z0; z < z1; ++z) {
    TIFFSetField(t, TIFFTAG_IMAGEWIDTH, static_cast<std::uint32_t>(v.dims[0]));
    TIFFSetField(t, TIFFTAG_IMAGELENGTH, static_cast<std::uint32_t>(v.dims[1]));
    TIFFSetField(t, TIFFTAG_BITSPERSAMPLE, static_cast<std::uint16_t>(8 * nb));
    TIFFSetField(t, TIFFTAG_SAMPLESPERPIXEL, static_cast<std::uint16_t>(1));
    TIFFSetField(t, TIFFTAG_SAMPLEFORMAT, static_cast<std::uint16_t>(s ? SAMPLEFORMAT_INT : SAMPLEFORMAT_UINT));
    TIFFSetField(t, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(t, TIFFTAG_PLANARCONFIG, PLANARCONFIG_CONTIG);
    TIFFSetField(t, TIFFTAG_COMPRESSION, o.gzip ? COMPRESSION_ADOBE_DEFLATE : COMPRESSION_NONE);
    TIFFSetField(t, TIFFTAG_ROWSPERSTRIP, static_cast<std::uint32_t>(std::max<std::int64_t>(1, 65536 / (v.dims[0] * nb))));
    TIFFSetField(t, TIFFTAG_XRESOLUTION, static_cast<float>(1.0 / v.spacing.x()));
    TIFFSetField(t, TIFFTAG_YRESOLUTION, static_cast<float>(1.0 / v.spacing.y()));
    TIFFSetField(t, TIFFTAG_RESOLUTIONUNIT, RESUNIT_NONE);
    TIFFSetField(t, TIFFTAG_IMAGEDESCRIPTION, d.c_str());
    if (nz > 1) {
      TIFFSetField(t, TIFFTAG_SUBFILETYPE, FILETYPE_PAGE);
      TIFFSetField(t, TIFFTAG_PAGENUMBER, static_cast<std::uint16_t>(z - z0), static_cast<std::uint16_t>(nz));
    }
    std::copy(v.labels.begin() + v.index(0, 0, z), v.labels.begin() + v.index(0, 0, z) + slice.labels.size(),
              slice.labels.begin());
    const std::string bytes = encode_samples(slice, o.type, host, path);
    const std::size_t line = static_cast<std::size_t>(v.dims[0] * nb);
    for (std::int64_t y = 0; y < v.dims[1]; ++y)
      if (TIFFWriteScanline(t, const_cast<char*>(bytes.data()) + y * line, static_cast<std::uint32_t>(y), 0) < 0)
        fail(path, with_libtiff("cannot write slice " + std::to_string(z) + " row " + std::to_string(y)));
    if (!TIFFWriteDirectory(t)) fail(path, with_libtiff("cannot write slice " + std::to_string(z)));
  }
}

void write_one(const LabelVolume& v, const fs::path& file, std::int64_t z0, std::int64_t z1, const WriteOptions& o) {
  install_handlers();
  g_tiff_message.clear();
  TiffPtr t(TIFFOpen(file.c_str(), "w"));
  if (!t) fail(file.string(), with_libtiff("cannot open for writing"));
  write_pages(t.get(), v, z0, z1, o, file.string());
  t.reset();
  if (!g_tiff_message.empty()) fail(file.string(), with_libtiff("write failed"));
}

bool natural_less(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t i2 = i, j2 = j;
      while (i2 < a.size() && std::isdigit(static_cast<unsigned char>(a[i2]))) ++i2;
      while (j2 < b.size() && std::isdigit(static_cast<unsigned char>(b[j2]))) ++j2;
      const std::string na = a.substr(i, i2 - i), nb = b.substr(j, j2 - j);
      const auto sa = na.find_first_not_of('0'), sb = nb.find_first_not_of('0');
      const std::string ta = sa == std::string::npos ? "" : na.substr(sa), tb = sb == std::string::npos ? "" : nb.substr(sb);
      if (ta.size() != tb.size()) return ta.size() < tb.size();
      if (ta != tb) return ta < tb;
      i = i2, j = j2;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i, ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

}  // namespace

namespace {

// A multi-page TIFF, one page a slice.
class TiffSliceReader : public SliceReader {
 public:
  TiffSliceReader(const std::string& path, const ReadOptions& o) : t_(open_read(path)) {
    header_.path = path;
    const std::int64_t pages = TIFFNumberOfDirectories(t_.get());
    if (pages < 1 || !g_tiff_message.empty()) fail(path, with_libtiff("page chain damaged or empty (truncated?)"));
    first_ = page_info(t_.get(), path + ": page 0");
    header_.file_type = first_.type;
    const std::int64_t declared = read_geometry(t_.get(), header_);
    if (declared > 0 && declared != pages)
      fail(path, "tag ImageDescription: images=" + std::to_string(declared) + " but the file holds " +
                     std::to_string(pages) + " pages (truncated?)");
    header_.dims = {first_.width, first_.height, pages};
    finish(header_, o);
  }
  void read_slice(std::uint32_t* out) override {
    const std::string where = header_.path + ": page " + std::to_string(z_);
    if (z_ >= header_.dims[2]) fail(where, "read past the last page");
    if (z_ > 0 && !TIFFReadDirectory(t_.get())) fail(where, with_libtiff("cannot be read"));
    const PageInfo p = page_info(t_.get(), where);
    if (p.width != first_.width || p.height != first_.height)
      fail(where, "size " + std::to_string(p.width) + "x" + std::to_string(p.height) + " differs from page 0's " +
                      std::to_string(first_.width) + "x" + std::to_string(first_.height));
    if (p.type != first_.type)
      fail(where, std::string("sample type ") + to_string(p.type) + " differs from page 0's " + to_string(first_.type));
    read_page(t_.get(), p, out, where);
    ++z_;
  }

 private:
  TiffPtr t_;
  PageInfo first_;
  std::int64_t z_ = 0;
};

// A folder of single-page TIFF slices in natural name order.
class TiffFolderSliceReader : public SliceReader {
 public:
  TiffFolderSliceReader(const std::string& dir, const ReadOptions& o) {
    for (const auto& e : fs::directory_iterator(dir)) {
      if (!e.is_regular_file()) continue;
      std::string ext = e.path().extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
      if (ext == ".tif" || ext == ".tiff") files_.push_back(e.path().string());
    }
    if (files_.empty()) fail(dir, "folder holds no .tif/.tiff slices");
    std::sort(files_.begin(), files_.end(), natural_less);
    header_.path = dir;
    TiffPtr t = open_first(0);
    header_.file_type = first_.type;
    read_geometry(t.get(), header_);
    header_.dims = {first_.width, first_.height, static_cast<std::int64_t>(files_.size())};
    finish(header_, o);
  }
  void read_slice(std::uint32_t* out) override {
    if (z_ >= header_.dims[2]) fail(header_.path, "read past the last slice");
    const std::string& f = files_[static_cast<std::size_t>(z_)];
    TiffPtr t = open_first(z_);
    const PageInfo p = page_info(t.get(), f);
    if (p.width != first_.width || p.height != first_.height)
      fail(f, "size " + std::to_string(p.width) + "x" + std::to_string(p.height) + " differs from the first slice's " +
                  std::to_string(first_.width) + "x" + std::to_string(first_.height) + " (" + files_[0] + ")");
    if (p.type != first_.type)
      fail(f, std::string("sample type ") + to_string(p.type) + " differs from the first slice's " + to_string(first_.type));
    read_page(t.get(), p, out, f);
    ++z_;
  }

 private:
  // Opens slice z's file, which must hold one page; slice 0 also sets first_.
  TiffPtr open_first(std::int64_t z) {
    const std::string& f = files_[static_cast<std::size_t>(z)];
    TiffPtr t = open_read(f);
    const std::int64_t pages = TIFFNumberOfDirectories(t.get());
    if (pages != 1 || !g_tiff_message.empty())
      fail(f, "has " + std::to_string(pages) + " pages; a folder of slices wants one page per file");
    if (z == 0) first_ = page_info(t.get(), f);
    return t;
  }

  std::vector<std::string> files_;
  PageInfo first_;
  std::int64_t z_ = 0;
};

}  // namespace

std::unique_ptr<SliceReader> open_tiff(const std::string& path, const ReadOptions& o) {
  return std::make_unique<TiffSliceReader>(path, o);
}

std::unique_ptr<SliceReader> open_tiff_folder(const std::string& dir, const ReadOptions& o) {
  return std::make_unique<TiffFolderSliceReader>(dir, o);
}

void write_tiff(const LabelVolume& v, const std::string& path, const WriteOptions& o) {
  const fs::path tmp = temp_beside(path);
  try {
    write_one(v, tmp, 0, v.dims[2], o);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
  commit(tmp, path);
}

void write_tiff_folder(const LabelVolume& v, const std::string& dir, const WriteOptions& o) {
  // "out/" names the folder out: without the trailing separator the temporary goes beside it.
  fs::path target = fs::path(dir).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();
  std::error_code ec;
  if (fs::exists(target, ec) && !fs::is_directory(target, ec)) fail(dir, "exists and is not a folder");
  const fs::path tmp = temp_beside(target);
  fs::remove_all(tmp, ec);
  if (!fs::create_directories(tmp, ec)) fail(dir, "cannot create the temporary folder " + tmp.string() + ": " + ec.message());
  try {
    const int width = std::max<int>(4, static_cast<int>(std::to_string(v.dims[2] - 1).size()));
    for (std::int64_t z = 0; z < v.dims[2]; ++z) {
      std::string n = std::to_string(z);
      n.insert(0, static_cast<std::size_t>(std::max<int>(0, width - static_cast<int>(n.size()))), '0');
      write_one(v, tmp / ("slice_" + n + ".tif"), z, z + 1, o);
    }
  } catch (...) {
    fs::remove_all(tmp, ec);
    throw;
  }
  // A folder cannot be renamed over a non-empty one: the old one is moved aside first and
  // removed only once the new one is in place.
  if (fs::exists(target, ec)) {
    const fs::path old = target.string() + ".old." + std::to_string(::getpid());
    fs::rename(target, old, ec);
    if (ec) {
      fs::remove_all(tmp, ec);
      fail(dir, "cannot move the existing folder aside");
    }
    commit(tmp, target);
    fs::remove_all(old, ec);
  } else {
    commit(tmp, target);
  }
}

}  // namespace grains::volume::detail
