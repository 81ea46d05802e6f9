// Reading grain scans: point clouds and meshes from CT or laser scanners.
// The only public door to PCL/CGAL-based readers; no PCL or CGAL type crosses it.
//
// DRAFT INTERFACE (the scan-IO work owns and may extend it; the fitting work uses
// read_scan() and Scan's fields as named here).
#pragma once

#include <array>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::io {

// Thrown for unreadable or unusable input; what() names the file and the reason.
class ScanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Scan {
  std::string path;
  // Points in the scan's own frame minus `offset` (the centroid of the used vertices,
  // removed at read time so that second moments keep their precision far from the origin).
  std::vector<Vec3> points;
  Vec3 offset = Vec3::Zero();          // add back to return to the file's frame
  std::vector<std::array<int, 3>> triangles;  // empty for a point cloud; outward-wound when closed
  bool closed = false;                 // watertight 2-manifold mesh (volume etc. defined)
  std::vector<std::string> notes;      // what was repaired or is undefined (e.g. open mesh)
};

// Reads PLY (ascii/binary, float/double), PCD, STL (ascii/binary), OBJ, OFF, XYZ/CSV/TXT.
// Drops unused vertices, orients closed meshes outward, centres. Throws ScanError for an
// unreadable or unknown file, fewer than 10 points, non-finite values, or points that are
// collinear or coplanar.
Scan read_scan(const std::string& path);

}  // namespace grains::io
