// Private to the io module: the format readers, each behind a plain-data interface so that
// the PCL and CGAL headers stay inside read_pcl.cpp and read_cgal.cpp.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "grains/io/scan.h"

namespace grains::io::detail {

// What a reader returns before any checking: raw coordinates in the file's frame and
// polygons (any number of corners) as indices into `points`.
struct RawScan {
  std::vector<Vec3> points;
  std::vector<std::vector<int>> polygons;
  std::vector<std::string> notes;
};

// PLY, STL, OBJ, OFF through CGAL's polygon-soup readers (they read double PLY correctly).
// Throws ScanError naming `path`.
RawScan read_with_cgal(const std::string& path, ScanFormat format);
// The words of a header line (separated by spaces, tabs or a trailing '\r').
inline std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t s = i;
    while (i < line.size() && !(line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    if (i > s) out.push_back(line.substr(s, i - s));
  }
  return out;
}

// PLY in the common layouts (a vertex element with x y z, optionally one face element with
// one index list; ascii or binary) in one pass; nullopt for anything else or any value it
// cannot parse, which read_with_cgal then reads (or reports). Call after check_declared_counts.
std::optional<RawScan> read_ply_fast(const std::string& path);
// PCD through PCL, converting each coordinate field by its declared type.
RawScan read_pcd(const std::string& path);
// Checks the counts a header declares (PLY elements, OFF vertices/faces, binary STL
// triangles, PCD points) against the data that follows, reading no more than one line or
// record at a time. Throws ScanError naming `path`, the declared and the found counts.
void check_declared_counts(const std::string& path, ScanFormat format);
// Whitespace/comma/semicolon separated x y z per line; one optional header line; '#' comments.
RawScan read_xyz(const std::string& path);

}  // namespace grains::io::detail
