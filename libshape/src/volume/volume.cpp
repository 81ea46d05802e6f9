// Volume format dispatch, the sample codec, raw (grains-raw header or headerless) and NRRD.
#include "grains/volume/volume.h"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "detail.h"

namespace grains::volume {

namespace fs = std::filesystem;
using detail::fail;

namespace {

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

bool host_little() {
  const std::uint16_t one = 1;
  unsigned char c;
  std::memcpy(&c, &one, 1);
  return c == 1;
}

// The first `max` bytes of a file (its header); the samples are streamed, never held twice.
std::string read_head(const std::string& path, std::size_t max) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, std::string("cannot open: ") + std::strerror(errno));
  std::string s(max, '\0');
  in.read(s.data(), static_cast<std::streamsize>(max));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}

std::int64_t file_size(const std::string& path) {
  std::error_code ec;
  const auto n = fs::file_size(path, ec);
  if (ec) fail(path, "cannot read its size: " + ec.message());
  return static_cast<std::int64_t>(n);
}

constexpr std::int64_t kChunkSamples = 1 << 22;

// Whitespace-separated numbers of one header value; `key` names it in errors.
std::vector<double> parse_numbers(const std::string& path, const std::string& key, const std::string& text) {
  std::vector<double> out;
  std::istringstream ss(text);
  std::string tok;
  while (ss >> tok) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(v))
      fail(path, "key \"" + key + "\": value \"" + tok + "\" is not a finite number");
    out.push_back(v);
  }
  return out;
}

std::array<std::int64_t, 3> parse_dims(const std::string& path, const std::string& key, const std::string& text) {
  const auto n = parse_numbers(path, key, text);
  if (n.size() != 3)
    fail(path, "key \"" + key + "\": expected 3 sizes, found " + std::to_string(n.size()) + " (\"" + text + "\")");
  std::array<std::int64_t, 3> d{};
  for (int i = 0; i < 3; ++i) {
    if (n[i] < 1 || n[i] != std::floor(n[i]) || n[i] > 1e6)
      fail(path, "key \"" + key + "\": size " + std::to_string(n[i]) + " must be a positive integer (at most 1e6)");
    d[i] = static_cast<std::int64_t>(n[i]);
  }
  return d;
}

Vec3 parse_vec3(const std::string& path, const std::string& key, const std::string& text) {
  const auto n = parse_numbers(path, key, text);
  if (n.size() != 3)
    fail(path, "key \"" + key + "\": expected 3 numbers, found " + std::to_string(n.size()) + " (\"" + text + "\")");
  return {n[0], n[1], n[2]};
}

ByteOrder parse_order(const std::string& path, const std::string& key, const std::string& v) {
  const std::string l = lower(v);
  if (l == "little") return ByteOrder::Little;
  if (l == "big") return ByteOrder::Big;
  fail(path, "key \"" + key + "\": byte order \"" + v + "\" is neither little nor big");
}

SampleType need_type(const std::string& path, const std::string& key, const std::string& v) {
  if (auto t = parse_sample_type(v)) return *t;
  fail(path, "key \"" + key + "\": sample type \"" + v +
                 "\" is not supported (labels need an integer type: uint8, uint16, uint32, int8, int16, int32)");
}

void check_size(const std::string& path, std::int64_t have, std::int64_t offset, const LabelVolume& v, SampleType t) {
  const std::int64_t need = v.voxels() * bytes_of(t);
  if (have - offset < need)
    fail(path, "truncated: " + std::to_string(v.dims[0]) + "x" + std::to_string(v.dims[1]) + "x" +
                   std::to_string(v.dims[2]) + " " + to_string(t) + " samples need " + std::to_string(need) +
                   " bytes from offset " + std::to_string(offset) + ", the file has " +
                   std::to_string(std::max<std::int64_t>(0, have - offset)));
  if (have - offset > need)
    fail(path, "size mismatch: " + std::to_string(have - offset - need) + " bytes after the " + std::to_string(need) +
                   " bytes of samples that start at offset " + std::to_string(offset) +
                   " (wrong dimensions or type?)");
}

// Where and how the samples of a raw or NRRD file lie.
struct SampleLayout {
  std::string data_path;
  std::int64_t offset = 0;
  SampleType type = SampleType::U8;
  ByteOrder order = ByteOrder::Little;
  bool gzip = false;
};

// The samples from `offset` (to the end of the file, whose size must match; or a gzip/zlib
// stream that must hold exactly the samples), one slice at a time.
class SampleSliceReader : public SliceReader {
 public:
  SampleSliceReader(LabelVolume header, SampleLayout l) : l_(std::move(l)) {
    header_ = std::move(header);
    const std::string& path = l_.data_path;
    if (!l_.gzip) {
      check_size(path, file_size(path), l_.offset, header_, l_.type);
    } else if (l_.offset > file_size(path)) {
      fail(path, "truncated: no gzip data after the header");
    }
    in_.open(path, std::ios::binary);
    if (!in_) fail(path, std::string("cannot open: ") + std::strerror(errno));
    in_.seekg(l_.offset);
    nb_ = bytes_of(l_.type);
    slice_ = header_.dims[0] * header_.dims[1];
    want_ = header_.voxels() * nb_;
    buf_.resize(static_cast<std::size_t>(slice_ * nb_));
    if (l_.gzip) {
      src_.resize(1 << 20);
      if (inflateInit2(&zs_, 15 + 32) != Z_OK) fail(path, "zlib cannot start");  // 32: gzip or zlib header
      zlib_open_ = true;
    }
  }
  ~SampleSliceReader() override {
    if (zlib_open_) inflateEnd(&zs_);
  }

  void read_slice(std::uint32_t* out) override {
    const std::string& path = l_.data_path;
    const std::int64_t bytes = slice_ * nb_;
    if (produced_ + bytes > want_) fail(header_.path, "read past the last slice");
    if (!l_.gzip) {
      in_.read(reinterpret_cast<char*>(buf_.data()), static_cast<std::streamsize>(bytes));
      if (in_.gcount() != bytes)
        fail(path, "truncated while reading: samples stop at byte " +
                       std::to_string(l_.offset + produced_ + in_.gcount()));
      detail::decode_samples(buf_.data(), slice_, l_.type, l_.order, out, header_.path, l_.offset + produced_,
                             produced_ / nb_);
      produced_ += bytes;
      return;
    }
    zs_.next_out = buf_.data();
    zs_.avail_out = static_cast<uInt>(bytes);
    while (zs_.avail_out > 0) {
      if (zs_.avail_in == 0 && !eof_) refill();
      rc_ = inflate(&zs_, Z_NO_FLUSH);
      if (rc_ == Z_DATA_ERROR || rc_ == Z_NEED_DICT || rc_ == Z_MEM_ERROR) corrupt();
      if (rc_ == Z_STREAM_END) break;
      if (rc_ == Z_BUF_ERROR && zs_.avail_in == 0 && eof_) break;  // input ended before the samples
    }
    const std::int64_t got = bytes - zs_.avail_out;
    if (got < bytes)
      fail(path, "truncated gzip data: " + std::to_string(produced_ + got) + " of " + std::to_string(want_) +
                     " bytes of samples decompressed from the data starting at offset " + std::to_string(l_.offset));
    detail::decode_samples(buf_.data(), slice_, l_.type, l_.order, out, header_.path, produced_, produced_ / nb_);
    produced_ += bytes;
    if (produced_ == want_) check_end();
  }

 private:
  void refill() {
    in_.read(reinterpret_cast<char*>(src_.data()), static_cast<std::streamsize>(src_.size()));
    zs_.next_in = src_.data();
    zs_.avail_in = static_cast<uInt>(in_.gcount());
    eof_ = in_.gcount() == 0 || !in_;
  }
  [[noreturn]] void corrupt() {
    fail(l_.data_path, "gzip data corrupt at compressed byte " +
                           std::to_string(l_.offset + static_cast<std::int64_t>(zs_.total_in)) +
                           (zs_.msg ? " (" + std::string(zs_.msg) + ")" : ""));
  }
  // Every sample is in: the stream must end here.
  void check_end() {
    if (rc_ == Z_STREAM_END) return;
    if (zs_.avail_in == 0 && !eof_) refill();
    unsigned char extra;
    zs_.next_out = &extra;
    zs_.avail_out = 1;
    rc_ = inflate(&zs_, Z_NO_FLUSH);
    if (rc_ == Z_DATA_ERROR) corrupt();
    if (rc_ != Z_STREAM_END && zs_.avail_out == 0)
      fail(l_.data_path, "size mismatch: the gzip data holds more than the " + std::to_string(want_) +
                             " bytes the header's sizes and type give");
  }

  SampleLayout l_;
  std::ifstream in_;
  int nb_ = 1;
  std::int64_t slice_ = 0, want_ = 0, produced_ = 0;  // bytes of samples decoded so far
  std::vector<unsigned char> buf_, src_;
  z_stream zs_{};
  bool zlib_open_ = false, eof_ = false;
  int rc_ = Z_OK;
};

// ---- raw ----------------------------------------------------------------------------------

constexpr const char* kRawMagic = "grains-raw 1";

LabelVolume read_raw(const std::string& path, const ReadOptions& o, SampleLayout& layout) {
  const std::string bytes = read_head(path, 65536);
  LabelVolume v;
  v.path = path;
  std::int64_t offset = 0;
  SampleType type{};
  ByteOrder order = o.raw_byte_order;
  if (bytes.rfind(kRawMagic, 0) == 0) {
    // The header: "key value" lines up to a line "end".
    std::size_t pos = 0;
    bool ended = false, have_dims = false, have_type = false;
    int line_no = 0;
    while (pos < bytes.size() && pos < 65536) {
      const std::size_t nl = bytes.find('\n', pos);
      if (nl == std::string::npos) break;
      const std::string line = trim(bytes.substr(pos, nl - pos));
      pos = nl + 1;
      ++line_no;
      if (line_no == 1 || line.empty() || line[0] == '#') continue;
      if (line == "end") {
        ended = true;
        break;
      }
      const auto sp = line.find_first_of(" \t");
      const std::string key = line.substr(0, sp), val = sp == std::string::npos ? "" : trim(line.substr(sp));
      const std::string where = path + ":" + std::to_string(line_no);
      if (key == "dims") {
        v.dims = parse_dims(where, key, val);
        have_dims = true;
      } else if (key == "type") {
        type = need_type(where, key, val);
        have_type = true;
      } else if (key == "byte_order") {
        order = parse_order(where, key, val);
      } else if (key == "spacing") {
        v.spacing = parse_vec3(where, key, val);
      } else if (key == "origin") {
        v.origin = parse_vec3(where, key, val);
      } else {
        fail(where, "unknown key \"" + key + "\" (grains-raw knows dims, type, byte_order, spacing, origin, end)");
      }
    }
    if (!ended) fail(path, "grains-raw header has no \"end\" line within its first 64 KiB");
    if (!have_dims) fail(path, "grains-raw header lacks key \"dims\"");
    if (!have_type) fail(path, "grains-raw header lacks key \"type\"");
    offset = static_cast<std::int64_t>(pos);
  } else {
    if (!o.raw_dims || !o.raw_type)
      fail(path, "a headerless raw file needs its dimensions and sample type as options (--raw-dims, --raw-type); "
                 "it does not start with \"" + std::string(kRawMagic) + "\"");
    v.dims = *o.raw_dims;
    type = *o.raw_type;
    offset = o.raw_offset;
    if (offset < 0) fail(path, "raw offset " + std::to_string(offset) + " is negative");
  }
  v.file_type = type;
  layout = {path, offset, type, order, false};
  return v;
}

void write_raw(const LabelVolume& v, const std::string& path, const WriteOptions& o) {
  std::ostringstream h;
  h.precision(17);
  if (o.raw_header) {
    h << kRawMagic << "\n"
      << "dims " << v.dims[0] << " " << v.dims[1] << " " << v.dims[2] << "\n"
      << "type " << to_string(o.type) << "\n"
      << "byte_order " << (o.byte_order == ByteOrder::Little ? "little" : "big") << "\n"
      << "spacing " << v.spacing.x() << " " << v.spacing.y() << " " << v.spacing.z() << "\n"
      << "origin " << v.origin.x() << " " << v.origin.y() << " " << v.origin.z() << "\n"
      << "end\n";
  }
  detail::write_bytes_atomically(path, h.str() + detail::encode_samples(v, o.type, o.byte_order, path));
}

// ---- NRRD ---------------------------------------------------------------------------------

LabelVolume read_nrrd(const std::string& path, const ReadOptions&, SampleLayout& layout) {
  // The header ends at the first empty line; 1 MiB is far more than any header needs.
  const std::string bytes = read_head(path, 1 << 20);
  if (bytes.rfind("NRRD000", 0) != 0 || bytes.size() < 8 || bytes[7] < '1' || bytes[7] > '5')
    fail(path, "offset 0: not a NRRD file (expected magic NRRD0001..NRRD0005, found \"" +
                   bytes.substr(0, std::min<std::size_t>(8, bytes.size())) + "\")");
  LabelVolume v;
  v.path = path;
  std::size_t pos = 0;
  int line_no = 0;
  bool have_type = false, have_sizes = false, have_dim = false, ended = false;
  SampleType type{};
  ByteOrder order = ByteOrder::Little;
  bool endian_given = false;
  std::string encoding = "raw", data_file;
  std::int64_t byte_skip = 0;
  while (pos < bytes.size()) {
    const std::size_t nl = bytes.find('\n', pos);
    const std::string raw_line = bytes.substr(pos, nl == std::string::npos ? std::string::npos : nl - pos);
    pos = nl == std::string::npos ? bytes.size() : nl + 1;
    ++line_no;
    const std::string line = trim(raw_line);
    if (line_no == 1) continue;
    if (line.empty()) {
      ended = true;
      break;
    }
    if (line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no);
    if (line.find(":=") != std::string::npos) continue;  // key/value pairs: free metadata
    const auto colon = line.find(": ");
    if (colon == std::string::npos) fail(where, "expected \"field: value\", found \"" + line + "\"");
    const std::string field = lower(trim(line.substr(0, colon))), val = trim(line.substr(colon + 2));
    if (field == "type") {
      type = need_type(where, field, val);
      have_type = true;
    } else if (field == "dimension") {
      if (val != "3") fail(where, "key \"dimension\": value " + val + " (a label volume has dimension 3)");
      have_dim = true;
    } else if (field == "sizes") {
      v.dims = parse_dims(where, field, val);
      have_sizes = true;
    } else if (field == "endian") {
      order = parse_order(where, field, val);
      endian_given = true;
    } else if (field == "encoding") {
      encoding = lower(val);
      if (encoding == "gz") encoding = "gzip";
      if (encoding != "raw" && encoding != "gzip")
        fail(where, "key \"encoding\": value \"" + val + "\" is not supported (raw, gzip)");
    } else if (field == "spacings") {
      v.spacing = parse_vec3(where, field, val);
    } else if (field == "space origin") {
      std::string s = val;
      std::replace_if(s.begin(), s.end(), [](char c) { return c == '(' || c == ')' || c == ','; }, ' ');
      v.origin = parse_vec3(where, field, s);
    } else if (field == "space directions") {
      std::string s = val;
      std::replace_if(s.begin(), s.end(), [](char c) { return c == '(' || c == ')' || c == ','; }, ' ');
      const auto n = parse_numbers(where, field, s);
      if (n.size() != 9) fail(where, "key \"space directions\": expected three 3-vectors, found \"" + val + "\"");
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          if (a != b && std::abs(n[3 * a + b]) > 1e-9 * std::abs(n[3 * a + a]))
            fail(where, "key \"space directions\": \"" + val +
                            "\" is not axis-aligned (oblique or permuted axes are not supported)");
      v.spacing = {std::abs(n[0]), std::abs(n[4]), std::abs(n[8])};
      if (n[0] < 0 || n[4] < 0 || n[8] < 0)
        fail(where, "key \"space directions\": \"" + val + "\" flips an axis (negative direction not supported)");
    } else if (field == "data file" || field == "datafile") {
      data_file = val;
    } else if (field == "byte skip" || field == "byteskip") {
      const auto n = parse_numbers(where, field, val);
      if (n.size() != 1 || n[0] < 0 || n[0] != std::floor(n[0]))
        fail(where, "key \"byte skip\": value \"" + val + "\" must be an integer >= 0");
      byte_skip = static_cast<std::int64_t>(n[0]);
    } else if (field == "line skip" || field == "lineskip") {
      if (val != "0") fail(where, "key \"line skip\": value " + val + " is not supported (0 only)");
    }
    // Other fields (content, kinds, space, units, centerings, ...) do not change the samples.
  }
  if (!have_type) fail(path, "NRRD header lacks field \"type\"");
  if (!have_dim) fail(path, "NRRD header lacks field \"dimension\"");
  if (!have_sizes) fail(path, "NRRD header lacks field \"sizes\"");
  if (bytes_of(type) > 1 && !endian_given) fail(path, "NRRD header lacks field \"endian\" (needed for " +
                                                          std::string(to_string(type)) + ")");
  v.file_type = type;
  std::string data_path = path;
  std::int64_t offset = static_cast<std::int64_t>(pos);
  if (!data_file.empty()) {
    if (data_file.rfind("LIST", 0) == 0 || data_file.find('%') != std::string::npos)
      fail(path, "key \"data file\": value \"" + data_file + "\" (lists and patterns of data files are not supported)");
    fs::path p(data_file);
    if (p.is_relative()) p = fs::path(path).parent_path() / p;
    data_path = p.string();
    offset = 0;
  } else if (!ended) {
    fail(path, "NRRD header does not end with an empty line (no data follows)");
  }
  offset += byte_skip;
  layout = {data_path, offset, type, order, encoding != "raw"};
  return v;
}

std::string deflate_gzip(const std::string& data, const std::string& path) {
  z_stream zs{};
  if (deflateInit2(&zs, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) fail(path, "zlib cannot start");
  std::string out(deflateBound(&zs, data.size()) + 64, '\0');
  zs.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  zs.avail_in = static_cast<uInt>(data.size());
  zs.next_out = reinterpret_cast<Bytef*>(out.data());
  zs.avail_out = static_cast<uInt>(out.size());
  const int rc = deflate(&zs, Z_FINISH);
  out.resize(zs.total_out);
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) fail(path, "gzip compression failed");
  return out;
}

void write_nrrd(const LabelVolume& v, const std::string& path, const WriteOptions& o) {
  std::ostringstream h;
  h.precision(17);
  h << "NRRD0004\n# written by grains\n"
    << "type: " << to_string(o.type) << "\n"
    << "dimension: 3\n"
    << "space: 3D-right-handed\n"
    << "sizes: " << v.dims[0] << " " << v.dims[1] << " " << v.dims[2] << "\n"
    << "space directions: (" << v.spacing.x() << ",0,0) (0," << v.spacing.y() << ",0) (0,0," << v.spacing.z()
    << ")\n"
    << "kinds: domain domain domain\n"
    << "endian: " << (o.byte_order == ByteOrder::Little ? "little" : "big") << "\n"
    << "encoding: " << (o.gzip ? "gzip" : "raw") << "\n"
    << "space origin: (" << v.origin.x() << "," << v.origin.y() << "," << v.origin.z() << ")\n\n";
  std::string data = detail::encode_samples(v, o.type, o.byte_order, path);
  if (o.gzip) data = deflate_gzip(data, path);
  detail::write_bytes_atomically(path, h.str() + data);
}

}  // namespace

// ---- shared -------------------------------------------------------------------------------

namespace detail {

ByteOrder host_order() { return host_little() ? ByteOrder::Little : ByteOrder::Big; }

void fail(const std::string& path, const std::string& what) { throw VolumeError(path + ": " + what); }

void decode_samples(const unsigned char* b, std::int64_t count, SampleType type, ByteOrder order, std::uint32_t* out,
                    const std::string& path, std::int64_t data_offset, std::int64_t first) {
  const int n = bytes_of(type);
  const bool swap = (order == ByteOrder::Little) != host_little();
  const bool is_signed = type == SampleType::I8 || type == SampleType::I16 || type == SampleType::I32;
  for (std::int64_t i = 0; i < count; ++i) {
    unsigned char s[4];
    const unsigned char* p = b + i * n;
    for (int k = 0; k < n; ++k) s[k] = swap ? p[n - 1 - k] : p[k];
    std::int64_t val = 0;
    switch (type) {
      case SampleType::U8: val = s[0]; break;
      case SampleType::I8: val = static_cast<std::int8_t>(s[0]); break;
      case SampleType::U16: { std::uint16_t x; std::memcpy(&x, s, 2); val = x; break; }
      case SampleType::I16: { std::int16_t x; std::memcpy(&x, s, 2); val = x; break; }
      case SampleType::U32: { std::uint32_t x; std::memcpy(&x, s, 4); val = x; break; }
      case SampleType::I32: { std::int32_t x; std::memcpy(&x, s, 4); val = x; break; }
    }
    if (is_signed && val < 0)
      fail(path, "byte offset " + std::to_string(data_offset + i * n) + " (voxel " + std::to_string(first + i) +
                       "): label " + std::to_string(val) + " is negative");
    out[i] = static_cast<std::uint32_t>(val);
  }
}

std::string encode_samples(const LabelVolume& v, SampleType type, ByteOrder order, const std::string& path) {
  const int n = bytes_of(type);
  const std::uint64_t max = type == SampleType::U8    ? 0xffu
                            : type == SampleType::U16 ? 0xffffu
                            : type == SampleType::U32 ? 0xffffffffu
                            : type == SampleType::I8  ? 0x7fu
                            : type == SampleType::I16 ? 0x7fffu
                                                      : 0x7fffffffu;
  const bool swap = (order == ByteOrder::Little) != host_little();
  std::string out(v.labels.size() * static_cast<std::size_t>(n), '\0');
  for (std::size_t i = 0; i < v.labels.size(); ++i) {
    const std::uint32_t l = v.labels[i];
    if (l > max)
      fail(path, "voxel " + std::to_string(i) + ": label " + std::to_string(l) + " does not fit sample type " +
                     to_string(type));
    unsigned char s[4];
    if (n == 1) {
      s[0] = static_cast<unsigned char>(l);
    } else if (n == 2) {
      const std::uint16_t x = static_cast<std::uint16_t>(l);
      std::memcpy(s, &x, 2);
    } else {
      std::memcpy(s, &l, 4);
    }
    for (int k = 0; k < n; ++k) out[i * n + k] = static_cast<char>(swap ? s[n - 1 - k] : s[k]);
  }
  return out;
}

void finish(LabelVolume& v, const ReadOptions& o) {
  if (o.spacing) v.spacing = *o.spacing;
  if (o.origin) v.origin = *o.origin;
  for (int a = 0; a < 3; ++a) {
    if (v.dims[a] < 1) fail(v.path, "dimension " + std::to_string(a) + " is " + std::to_string(v.dims[a]));
    if (!(v.spacing[a] > 0) || !std::isfinite(v.spacing[a]))
      fail(v.path, "voxel size " + std::to_string(v.spacing[a]) + " along axis " + std::to_string(a) +
                       " must be positive and finite");
    if (!std::isfinite(v.origin[a])) fail(v.path, "origin is not finite");
  }
}

fs::path temp_beside(const fs::path& target) {
  fs::path tmp = target;
  tmp += ".tmp." + std::to_string(::getpid());
  return tmp;
}

void commit(const fs::path& tmp, const fs::path& target) {
  std::error_code ec;
  fs::rename(tmp, target, ec);
  if (ec) {
    std::error_code ec2;
    fs::remove_all(tmp, ec2);
    fail(target.string(), "cannot rename the temporary " + tmp.string() + " into place: " + ec.message());
  }
}

void write_bytes_atomically(const std::string& path, const std::string& bytes) {
  const fs::path tmp = temp_beside(path);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail(path, "cannot open for writing (temporary " + tmp.string() + ")");
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      fail(path, "write failed (disk full?)");
    }
  }
  commit(tmp, path);
}

}  // namespace detail

void LabelVolume::resize(const std::array<std::int64_t, 3>& d, std::uint32_t fill) {
  for (int a = 0; a < 3; ++a)
    if (d[a] < 1) throw VolumeError("volume dimension " + std::to_string(a) + " = " + std::to_string(d[a]) + " must be >= 1");
  dims = d;
  labels.assign(static_cast<std::size_t>(voxels()), fill);
}

VolumeFormat format_of(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return VolumeFormat::TiffFolder;
  const std::string ext = lower(fs::path(path).extension().string());
  if (ext == ".raw") return VolumeFormat::Raw;
  if (ext == ".nrrd" || ext == ".nhdr") return VolumeFormat::Nrrd;
  if (ext == ".vti") return VolumeFormat::Vti;
  if (ext == ".tif" || ext == ".tiff") return VolumeFormat::Tiff;
  return VolumeFormat::Unknown;
}

const char* to_string(VolumeFormat f) {
  switch (f) {
    case VolumeFormat::Raw: return "raw";
    case VolumeFormat::Nrrd: return "nrrd";
    case VolumeFormat::Vti: return "vti";
    case VolumeFormat::Tiff: return "tiff";
    case VolumeFormat::TiffFolder: return "tiff-folder";
    case VolumeFormat::Unknown: break;
  }
  return "unknown";
}

const char* to_string(SampleType t) {
  switch (t) {
    case SampleType::U8: return "uint8";
    case SampleType::U16: return "uint16";
    case SampleType::U32: return "uint32";
    case SampleType::I8: return "int8";
    case SampleType::I16: return "int16";
    case SampleType::I32: return "int32";
  }
  return "?";
}

int bytes_of(SampleType t) {
  switch (t) {
    case SampleType::U8: case SampleType::I8: return 1;
    case SampleType::U16: case SampleType::I16: return 2;
    case SampleType::U32: case SampleType::I32: return 4;
  }
  return 1;
}

std::optional<SampleType> parse_sample_type(const std::string& s0) {
  const std::string s = lower(trim(s0));
  if (s == "uint8" || s == "uchar" || s == "unsigned char" || s == "uint8_t") return SampleType::U8;
  if (s == "int8" || s == "signed char" || s == "int8_t") return SampleType::I8;
  if (s == "uint16" || s == "ushort" || s == "unsigned short" || s == "unsigned short int" || s == "uint16_t")
    return SampleType::U16;
  if (s == "int16" || s == "short" || s == "short int" || s == "signed short" || s == "signed short int" ||
      s == "int16_t")
    return SampleType::I16;
  if (s == "uint32" || s == "uint" || s == "unsigned int" || s == "uint32_t") return SampleType::U32;
  if (s == "int32" || s == "int" || s == "signed int" || s == "int32_t") return SampleType::I32;
  return std::nullopt;
}

namespace {

// VTK reads a .vti whole; its slices are handed out from memory.
class WholeSliceReader : public SliceReader {
 public:
  explicit WholeSliceReader(LabelVolume v) { header_ = std::move(v); }
  void read_slice(std::uint32_t* out) override {
    const std::int64_t n = header_.dims[0] * header_.dims[1];
    if (z_ >= header_.dims[2]) fail(header_.path, "read past the last slice");
    std::copy_n(header_.labels.begin() + z_ * n, n, out);
    ++z_;
  }
  LabelVolume take() { return std::move(header_); }

 private:
  std::int64_t z_ = 0;
};

}  // namespace

std::unique_ptr<SliceReader> open_volume(const std::string& path, const ReadOptions& o) {
  std::error_code ec;
  if (!fs::exists(path, ec)) fail(path, "no such file or directory");
  std::unique_ptr<SliceReader> r;
  SampleLayout layout;
  // The header is checked (and the options applied) before any sample is read.
  auto checked = [&](LabelVolume v) {
    v.path = path;
    detail::finish(v, o);
    return v;
  };
  switch (format_of(path)) {
    case VolumeFormat::Raw: {
      LabelVolume h = checked(read_raw(path, o, layout));
      r = std::make_unique<SampleSliceReader>(std::move(h), layout);
      break;
    }
    case VolumeFormat::Nrrd: {
      LabelVolume h = checked(read_nrrd(path, o, layout));
      r = std::make_unique<SampleSliceReader>(std::move(h), layout);
      break;
    }
    case VolumeFormat::Vti: r = std::make_unique<WholeSliceReader>(checked(detail::read_vti(path))); break;
    case VolumeFormat::Tiff: r = detail::open_tiff(path, o); break;
    case VolumeFormat::TiffFolder: r = detail::open_tiff_folder(path, o); break;
    case VolumeFormat::Unknown:
      fail(path, "unknown volume format \"" + fs::path(path).extension().string() +
                     "\" (known: .raw .nrrd .nhdr .vti .tif .tiff, or a folder of .tif slices)");
  }
  return r;
}

LabelVolume read_volume(const std::string& path, const ReadOptions& o) {
  std::unique_ptr<SliceReader> r = open_volume(path, o);
  if (auto* whole = dynamic_cast<WholeSliceReader*>(r.get())) return whole->take();
  LabelVolume v = r->header();
  v.labels.assign(static_cast<std::size_t>(v.voxels()), 0);
  const std::int64_t n = v.dims[0] * v.dims[1];
  for (std::int64_t z = 0; z < v.dims[2]; ++z) r->read_slice(v.labels.data() + z * n);
  return v;
}

void write_volume(const LabelVolume& v, const std::string& path, VolumeFormat format, const WriteOptions& o) {
  if (static_cast<std::int64_t>(v.labels.size()) != v.voxels() || v.voxels() < 1)
    fail(path, "volume has " + std::to_string(v.labels.size()) + " labels for " + std::to_string(v.voxels()) +
                   " voxels");
  switch (format) {
    case VolumeFormat::Raw: write_raw(v, path, o); return;
    case VolumeFormat::Nrrd: write_nrrd(v, path, o); return;
    case VolumeFormat::Vti: detail::write_vti(v, path, o); return;
    case VolumeFormat::Tiff: detail::write_tiff(v, path, o); return;
    case VolumeFormat::TiffFolder: detail::write_tiff_folder(v, path, o); return;
    case VolumeFormat::Unknown: break;
  }
  fail(path, "cannot write an unknown volume format");
}

}  // namespace grains::volume
