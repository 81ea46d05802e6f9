// Reading grain scans: point clouds and meshes from CT or laser scanners.
// The only public door to PCL/CGAL-based readers; no PCL or CGAL type crosses it.
//
// Every reader's output goes through one checking and repair pass (see read_scan), so
// callers (fit, morphology) get points that are finite, centred, not degenerate, and a
// mesh that is either closed and outward-wound or flagged open.
#pragma once

#include <array>
#include <cstddef>
#include <stdexcept>
#include <span>
#include <string>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::io {

// Thrown for unreadable or unusable input; what() names the file and the reason.
class ScanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class ScanFormat { Unknown, Ply, Pcd, Stl, Obj, Off, Xyz };
// By extension (case-insensitive): .ply .pcd .stl .obj .off; .xyz .csv .txt .pts -> Xyz.
ScanFormat format_of(const std::string& path);
const char* to_string(ScanFormat format);

struct Scan {
  std::string path;
  ScanFormat format = ScanFormat::Unknown;
  // Points in the scan's own frame minus `offset` (the centroid of the used vertices,
  // removed at read time so that second moments keep their precision far from the origin).
  // For a mesh: only the vertices some triangle uses, exact duplicates welded.
  std::vector<Vec3> points;
  Vec3 offset = Vec3::Zero();          // add back to return to the file's frame
  std::vector<std::array<int, 3>> triangles;  // empty for a point cloud; outward-wound when closed
  bool closed = false;                 // watertight, edge-manifold, consistently wound mesh
  std::vector<std::string> notes;      // what was repaired or is undefined (e.g. open mesh)

  // What the file held and what was changed, for reports.
  std::size_t vertices_in_file = 0;    // as declared/read, before welding and dropping unused
  std::size_t unused_vertices = 0;     // vertices no face referenced (dropped)
  std::size_t welded_vertices = 0;     // exact duplicate positions merged into one
  std::size_t boundary_edges = 0;      // edges with one incident face (open mesh)
  std::size_t nonmanifold_edges = 0;   // edges with more than two incident faces
  std::size_t components = 0;          // connected face components (0 for a cloud)
  bool flipped = false;                // some component was wound inward and was reversed

  bool is_mesh() const { return !triangles.empty(); }
};

// Indices (ascending) of a well-spread subsample of about `target` points (within 20 %, or
// all of them if there are no more): one point per occupied cell of a cubic voxel grid whose
// edge is chosen for that count, one point drawn per cell by a hash of its index (docs/fit.md, "Big
// clouds"). `spread` (if given) receives the largest distance of any point from the point
// kept for its cell (0 when all are kept).
std::vector<std::size_t> voxel_grid_subsample(std::span<const Vec3> points, std::size_t target,
                                              double* spread = nullptr);

// Reads PLY (ascii/binary, float/double), PCD, STL (ascii/binary), OBJ, OFF, XYZ/CSV/TXT.
// Drops unused vertices, orients closed meshes outward, centres. Throws ScanError for an
// unreadable or unknown file, fewer than 10 points, non-finite values, or points that are
// collinear or coplanar.
Scan read_scan(const std::string& path);

// The same checks and repairs as read_scan, on data already in memory (points in any frame,
// triangles as vertex indices, possibly empty). `name` stands for the file in messages.
// Throws ScanError naming `name` and the reason.
Scan make_scan(std::vector<Vec3> points, std::vector<std::array<int, 3>> triangles,
               const std::string& name = "<memory>");

// Expands command-line INPUT arguments into a sorted, de-duplicated list of files:
// a directory gives its files (not recursive) with a recognised scan extension, a pattern
// with * ? or [ is expanded as a shell glob, anything else is passed through unchanged (so
// a missing file is reported by read_scan, per file, in a batch). Throws ScanError for a
// directory holding no scan files or a pattern matching nothing.
std::vector<std::string> expand_inputs(const std::vector<std::string>& args);

}  // namespace grains::io
