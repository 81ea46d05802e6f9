// Watertight triangulated surface of a poly-superellipsoid, and STL / PLY / OBJ writers.
//
// The mesh is the cube map (surface.h) of a graded grid on the cube's surface: 2N
// intervals per cube edge (N per octant), vertices shared through their lattice index, so
// the mesh is closed and 2-manifold by construction (every edge in exactly two triangles,
// V - E + F = 2). Triangles are ordered counter-clockwise seen from outside (outward
// normals). Every vertex lies on the surface (F = 1 to rounding). The grid lines include
// the cube edges (edges of blocky shapes) and the axis planes (ridges of sharp shapes), and
// the spacing is graded towards the cube edges when an exponent is below 1 and towards the
// axis planes when one is above 1, so both limits are resolved.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"

namespace grains {

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<Vec3> normals;  // per vertex, unit, outward (the shape's analytic normal)
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

// resolution N >= 1 (intervals per octant face side): 24 N^2 + 2 vertices, 48 N^2 triangles.
// Throws std::invalid_argument for N < 1 or N > 2048.
TriangleMesh surface_mesh(const PolySuperellipsoid& shape, int resolution);

// Enclosed volume (divergence theorem) and total area of a closed mesh.
double mesh_volume(const TriangleMesh& mesh);
double mesh_area(const TriangleMesh& mesh);

struct MeshTopology {
  std::size_t edges = 0;
  std::size_t boundary_edges = 0;      // used by one triangle
  std::size_t nonmanifold_edges = 0;   // used by more than two
  std::size_t misoriented_edges = 0;   // two triangles traverse it in the same direction
  std::size_t degenerate_triangles = 0;  // repeated vertex index
  bool watertight() const {
    return edges > 0 && boundary_edges == 0 && nonmanifold_edges == 0 && misoriented_edges == 0 &&
           degenerate_triangles == 0;
  }
};
MeshTopology mesh_topology(const TriangleMesh& mesh);

// Unknown file extension (message names it).
class MeshFormatError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

enum class MeshFormat { Stl, Ply, Obj };
// From the file name's extension (case-insensitive .stl, .ply, .obj); throws MeshFormatError.
MeshFormat mesh_format_for(const std::string& path);

// Write binary STL (little-endian, float32), ASCII PLY (double vertices + normals) or OBJ
// (v, vn, f). Written to a temporary file in the same folder, then renamed: a failed write
// leaves nothing behind. Throws MeshFormatError for an unknown extension, std::runtime_error
// (naming the file) for I/O failures.
void write_mesh(const TriangleMesh& mesh, const std::string& path);
void write_mesh(const TriangleMesh& mesh, const std::string& path, MeshFormat format);

}  // namespace grains
