// Facet walls: a triangle mesh (read from STL) as a wall, e.g. a silo or funnel container.
// The mesh may translate with the wall's velocity (world = wall.point + vertex); it does not
// rotate. Per particle the candidate facets come from a uniform grid of the facets' boxes
// (in mesh coordinates), so a step costs the facets near each particle, not all of them.
//
// Contacts: contact::collide_triangle per candidate facet (face, edge or vertex; two-sided).
// A mesh is a surface of many triangles, so two rules make a flat or concave part of it act
// like one smooth wall:
//  - an edge or vertex contact counts only if its normal lies in that feature's normal cone
//    on the mesh (it points away from every neighbouring vertex: a shared edge of a flat or
//    concave part has no such normals, a convex ridge or an open boundary does). This drops
//    the sideways "ghost" contacts at the seams between facets;
//  - contacts of one particle with one mesh whose normals agree (cos > kSameNormal) are
//    one contact (the deepest): a grain on the seam of two coplanar facets, or on a convex
//    ridge seen from both facets, is pushed once.
// Forces use the wall's material and the walls' law (contacts.cpp's apply_law, shared).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/shape/poly_superellipsoid.h"

namespace grains::dem {

class StlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// STL, ASCII or binary (told apart by content, not by the first word: binary files may
// start with "solid"). Triangles as three corners each. Throws StlError (naming the file)
// if it cannot be opened or read, is truncated, holds non-finite values or no triangle.
std::vector<std::array<Vec3, 3>> read_stl(const std::string& path);
// Writes ASCII STL (tests and the shipped scenes' containers).
void write_stl(const std::string& path, const std::vector<std::array<Vec3, 3>>& triangles,
               const std::string& name = "grains");

// A welded mesh with the adjacency the contact rules need and a grid of its facets.
struct FacetMesh {
  std::vector<Vec3> v;                            // welded vertices (mesh coordinates)
  std::vector<std::array<std::uint32_t, 3>> tri;  // degenerate triangles dropped
  std::vector<Vec3> tri_lo, tri_hi;               // per-triangle boxes
  // Per triangle edge e = 3 t + k (corners k, k+1): the far corners of every triangle
  // sharing it, CSR. Per vertex: its neighbour vertices, CSR.
  std::vector<std::uint32_t> edge_off, edge_far, vert_off, vert_nb;
  // Grid of triangle boxes: cell (i, j, k) lists the triangles whose box overlaps it.
  Vec3 origin = Vec3::Zero();
  double cell = 1;
  std::array<int, 3> dims{1, 1, 1};
  std::vector<std::uint32_t> cell_off, cell_tri;

  // Welds exact duplicate corners, drops zero-area triangles (returns how many in *dropped).
  static FacetMesh build(const std::vector<std::array<Vec3, 3>>& triangles, std::size_t* dropped = nullptr);
  // (Re)builds the grid with cells of about `cell_size` (capped to a bounded cell count).
  void build_grid(double cell_size);
  // Calls f(t) once for every triangle whose box overlaps [lo, hi] (mesh coordinates).
  // Allocation-free: a triangle in several cells is reported from the first cell (lowest
  // corner) of its box's overlap with the query box only.
  template <class F>
  void for_each_candidate(const Vec3& lo, const Vec3& hi, F&& f) const;
  // The normal-cone rule above: does the contact at `point` (on triangle t, mesh
  // coordinates) with unit normal `m` pointing from the wall to the particle belong to the
  // feature (edge or vertex, by `vertex`) it was found on?
  bool feature_accepts(std::uint32_t t, bool vertex, const Vec3& point, const Vec3& m) const;
  // Does no facet come within distance r of x (mesh coordinates; needs the grid)? The test
  // of particle placement: a grain inside its bounding ball of radius r touches no facet.
  bool ball_clear(const Vec3& x, double r) const;
  // Closed: every edge is shared by exactly two facets (a watertight surface). Returns the
  // number of edges that are not (0 for a closed mesh).
  std::size_t open_edges() const;
  // Is x (mesh coordinates) inside this closed mesh? Parity of the facets a ray from x
  // crosses, the majority of three rays in unrelated directions (a ray through an edge or a
  // vertex can count it twice or not at all; three rays rarely all do). Setup-time cost:
  // all facets per call.
  bool contains(const Vec3& x) const;
  Vec3 lo() const;
  Vec3 hi() const;
};

// Contacts of particles with mesh walls: up to kSlots per (mesh wall, particle), because a
// grain in a container touches a few facets (bottom and side, a corner) and the slots let
// each particle be handled by one thread without allocating. `prev` holds the last step's
// (for the tangential spring history, matched by facet, else by normal).
struct MeshContacts {
  static constexpr int kSlots = 6;
  struct Slot {
    Vec3 force = Vec3::Zero();   // on the particle
    Vec3 point = Vec3::Zero();   // contact point (world)
    Vec3 normal = Vec3::Zero();  // unit, wall -> particle
    Vec3 spring = Vec3::Zero();  // tangential spring (friction only)
    Vec3 warm = Vec3::Zero();    // cached detector normal
    double fn = 0, kn = 0, depth = 0;
    std::uint32_t facet = 0, pad = 0;
  };
  std::vector<int> wall;              // mesh index -> wall index
  std::vector<Slot> cur, prev;        // [(mesh * N + particle) * kSlots + s]
  std::vector<std::uint8_t> count, prev_count;  // [mesh * N + particle]
  std::int64_t dropped = 0;           // contacts beyond kSlots (cumulative; should stay 0)
  std::size_t size() const { return wall.size(); }
};

// Two contacts of one particle with one mesh are one when their normals agree this well.
inline constexpr double kSameNormal = 0.9999;

template <class F>
void FacetMesh::for_each_candidate(const Vec3& qlo, const Vec3& qhi, F&& f) const {
  std::array<int, 3> a, b;
  for (int d = 0; d < 3; ++d) {
    a[d] = static_cast<int>(std::floor((qlo[d] - origin[d]) / cell));
    b[d] = static_cast<int>(std::floor((qhi[d] - origin[d]) / cell));
    if (b[d] < 0 || a[d] >= dims[d]) return;
    a[d] = std::max(a[d], 0);
    b[d] = std::min(b[d], dims[d] - 1);
  }
  for (int i = a[0]; i <= b[0]; ++i)
    for (int j = a[1]; j <= b[1]; ++j)
      for (int k = a[2]; k <= b[2]; ++k) {
        const std::size_t c = (static_cast<std::size_t>(i) * dims[1] + j) * dims[2] + k;
        for (std::uint32_t e = cell_off[c]; e < cell_off[c + 1]; ++e) {
          const std::uint32_t t = cell_tri[e];
          const Vec3 &tl = tri_lo[t], &th = tri_hi[t];
          if ((tl.array() > qhi.array()).any() || (th.array() < qlo.array()).any()) continue;
          // First cell of the overlap of the two boxes: report the triangle there only.
          bool first = true;
          const int ijk[3] = {i, j, k};
          for (int d = 0; d < 3 && first; ++d) {
            const double lo_d = std::max(tl[d], qlo[d]);
            const int c0 = std::clamp(static_cast<int>(std::floor((lo_d - origin[d]) / cell)), 0, dims[d] - 1);
            first = c0 == ijk[d];
          }
          if (first) f(t);
        }
      }
}

}  // namespace grains::dem
