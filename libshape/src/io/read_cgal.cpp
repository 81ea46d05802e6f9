// PLY, STL, OBJ and OFF through CGAL's polygon-soup readers. CGAL reads `property double`
// PLY coordinates as doubles (PCL's PLY reader returns zeros for them), reads PLY files that
// hold only a vertex element (scanner point clouds), and both STL encodings.
// This is the only io file that includes CGAL: its headers cost tens of seconds per TU.
#include <cstddef>
#include <fstream>
#include <string>
#include <vector>

#include <CGAL/Simple_cartesian.h>
#include <CGAL/IO/OBJ.h>
#include <CGAL/IO/OFF.h>
#include <CGAL/IO/PLY.h>
#include <CGAL/IO/STL.h>

#include "readers.h"

namespace grains::io::detail {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;

}  // namespace

RawScan read_with_cgal(const std::string& path, ScanFormat format) {
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  bool ok = false;
  // CGAL's readers append to the ranges and return false on any parse failure; a partial
  // result is never used.
  // Any exception from CGAL's parsers means a file they cannot parse, not a crash of ours.
  try {
    switch (format) {
      case ScanFormat::Ply: ok = CGAL::IO::read_PLY(path, points, polygons); break;
      case ScanFormat::Stl: ok = CGAL::IO::read_STL(path, points, polygons); break;
      case ScanFormat::Obj: ok = CGAL::IO::read_OBJ(path, points, polygons); break;
      case ScanFormat::Off: ok = CGAL::IO::read_OFF(path, points, polygons); break;
      default: throw ScanError(path + ": internal error: format not read by CGAL");
    }
  } catch (const ScanError&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw ScanError(path + ": cannot parse as " + std::string(to_string(format)) +
                    " (it asks for more memory than there is)");
  } catch (const std::exception& e) {
    throw ScanError(path + ": cannot parse as " + std::string(to_string(format)) + " (" + e.what() + ")");
  }
  if (!ok)
    throw ScanError(path + ": cannot parse as " + to_string(format) +
                    " (malformed header, truncated data or a non-numeric value)");
  RawScan raw;
  raw.points.reserve(points.size());
  for (const Point& p : points) raw.points.emplace_back(p.x(), p.y(), p.z());
  raw.polygons.reserve(polygons.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    std::vector<int> poly;
    poly.reserve(polygons[f].size());
    for (std::size_t v : polygons[f]) {
      if (v >= points.size())
        throw ScanError(path + ": face " + std::to_string(f) + " refers to vertex " + std::to_string(v) +
                        " but the file has " + std::to_string(points.size()) + " vertices");
      poly.push_back(static_cast<int>(v));
    }
    raw.polygons.push_back(std::move(poly));
  }
  return raw;
}

}  // namespace grains::io::detail
