// VTK XML output for ParaView: particles (.vtu), the contact force network (.vtp), walls
// (.vtp), each as a time series collected in .pvd files. See docs/output.md for every array
// name, its units and how to view the shapes in ParaView.
//
// The frames are plain arrays (no engine types, no VTK types) so that the engine fills them
// with one copy loop per output step and this header stays cheap to include; VTK itself is
// only seen by libdem/src/dem/output/*.cpp. Frames can be reused between steps: clear()
// keeps their capacity.
//
// Conventions (SI units throughout; the engine's own units if it uses others):
//  - position: the shape-frame origin in world coordinates, i.e. the point where the eight
//    octants of the poly-superellipsoid meet (NOT the centre of mass of an asymmetric grain).
//  - quaternion: [w, x, y, z], unit, rotates shape-frame vectors into the world frame.
//  - shape: {rx+, rx-, ry+, ry-, rz+, rz-, e1, e2}, as PolySuperellipsoid::params().
//  - A per-item array that is left empty is not written (position / the end points are
//    required); a non-empty one must have exactly one entry per item, else the write throws
//    std::invalid_argument naming the array.
#pragma once

#include <cmath>

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace grains::dem {

using Vec3d = std::array<double, 3>;

// Extra named per-item arrays (e.g. "stress_xx", "displacement"), written next to the
// built-in ones. Names must be non-empty and must not clash with a built-in array.
struct NamedScalars {
  std::string name;
  std::vector<double> values;
};
struct NamedVectors {
  std::string name;
  std::vector<Vec3d> values;
};

struct ParticleFrame {
  std::vector<std::int64_t> id;
  std::vector<Vec3d> position;                  // required
  std::vector<std::array<double, 4>> quaternion;  // [w, x, y, z], world <- shape frame
  std::vector<std::array<double, 8>> shape;     // rx+, rx-, ry+, ry-, rz+, rz-, e1, e2
  std::vector<Vec3d> velocity;                  // m/s
  std::vector<Vec3d> angular_velocity;          // rad/s, world frame
  std::vector<Vec3d> force;                     // N, total force on the particle
  std::vector<std::int32_t> coordination;       // number of contacts (particles + walls)
  std::vector<NamedScalars> extra_scalars;
  std::vector<NamedVectors> extra_vectors;

  std::size_t size() const { return position.size(); }
  void clear();
};

// One line per contact: from end_a to end_b (the two particle centres, or the contact point
// and a centre: the engine's choice, documented in docs/output.md as centres by default).
struct ContactFrame {
  std::vector<std::array<std::int64_t, 2>> ids;  // particle ids; a wall contact uses the
                                                  // engine's convention (e.g. -1 - wall id)
  std::vector<Vec3d> end_a;                      // required
  std::vector<Vec3d> end_b;                      // required
  std::vector<Vec3d> contact_point;              // m
  std::vector<Vec3d> normal;                     // unit, from a towards b
  std::vector<Vec3d> force;                      // N, total contact force on a
  std::vector<double> normal_force;              // N, magnitude of the normal part
  std::vector<double> overlap;                   // m, penetration depth (>= 0 in contact)
  std::vector<NamedScalars> extra_scalars;
  std::vector<NamedVectors> extra_vectors;

  std::size_t size() const { return end_a.size(); }
  void clear();
};

// A plane wall drawn as a finite quad: corners centre +- half_u +- half_v. half_u and
// half_v are in-plane vectors whose lengths are the half-extents; normal is the side the
// particles are on.
struct PlaneWall {
  std::int64_t id = 0;
  Vec3d centre{0, 0, 0};
  Vec3d normal{0, 0, 1};
  Vec3d half_u{1, 0, 0};
  Vec3d half_v{0, 1, 0};
  Vec3d force{0, 0, 0};  // N, total force the particles exert on the wall
  bool operator==(const PlaneWall&) const = default;
};

// A facet (triangle) mesh wall, e.g. an STL container, in world coordinates.
struct MeshWall {
  std::int64_t id = 0;
  std::vector<Vec3d> vertices;
  std::vector<std::array<std::int32_t, 3>> triangles;  // indices into vertices
  Vec3d force{0, 0, 0};
  bool operator==(const MeshWall&) const = default;
};

struct WallFrame {
  std::vector<PlaneWall> planes;
  std::vector<MeshWall> meshes;
  void clear();
  bool operator==(const WallFrame&) const = default;
};

struct VtkWriteOptions {
  // Raw binary appended data, zlib-compressed when true (ParaView reads both). Uncompressed
  // is faster to write; compressed is ~2-3x smaller for settled packings.
  bool compress = true;
};

// Single-file writers. Each writes `path` atomically (a temporary file in the same folder,
// then a rename), so a reader never sees half a file. Throw std::invalid_argument for a
// malformed frame and std::runtime_error (naming the path) when writing fails.
void write_particles_vtu(const std::filesystem::path& path, const ParticleFrame& frame,
                         const VtkWriteOptions& options = {});
void write_contacts_vtp(const std::filesystem::path& path, const ContactFrame& frame,
                        const VtkWriteOptions& options = {});
void write_walls_vtp(const std::filesystem::path& path, const WallFrame& frame,
                     const VtkWriteOptions& options = {});
// Triangulated particle surfaces (for small runs: about 2 * resolution^2 triangles per
// particle), from the shape parameters and pose; point arrays "id" and "normal". Needs
// position, quaternion and shape.
void write_surfaces_vtp(const std::filesystem::path& path, const ParticleFrame& frame,
                        int resolution = 12, const VtkWriteOptions& options = {});

// One entry of a .pvd collection.
struct PvdEntry {
  double time = 0;
  std::string file;  // relative to the .pvd's folder
  bool operator==(const PvdEntry&) const = default;
};
// Writes a ParaView collection file atomically. Times are written with full precision.
void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries);
// Reads a .pvd written by write_pvd (or any .pvd whose DataSet elements carry timestep and
// file attributes). Throws std::runtime_error naming the file and line on malformed input.
std::vector<PvdEntry> read_pvd(const std::filesystem::path& path);

struct VtkSeriesOptions {
  VtkWriteOptions write;
  // > 0: also write surfaces_%06d.vtp with this parametric resolution (small runs only).
  int surface_resolution = 0;
  // true: keep the entries of existing .pvd files that lie strictly before the first time
  // written, and continue their numbering (for a resumed run). false: start afresh.
  bool append = false;
};

// A time series in `dir`: <basename>particles_%06d.vtu, <basename>contacts_%06d.vtp,
// <basename>walls_%06d.vtp (and surfaces) plus one .pvd per kind (<basename>particles.pvd,
// ...). basename is a prefix such as "" or "run1_". The data files of a frame are complete
// before the .pvd files that list them are (atomically) replaced, so an interrupted run
// leaves valid collections. Walls that did not change since the previous frame are not
// rewritten: the .pvd points at the earlier file.
class VtkSeries {
 public:
  explicit VtkSeries(std::filesystem::path dir, std::string basename = "",
                     VtkSeriesOptions options = {});
  // Writes frame number index() and returns it.
  std::size_t write(double time, const ParticleFrame& particles, const ContactFrame& contacts,
                    const WallFrame& walls);
  std::size_t index() const { return next_; }  // the number the next frame will get
  // Frames listed in the collections (a resumed run cuts them back to a checkpoint's count).
  std::size_t frames() const { return particles_.size(); }
  double last_time() const { return particles_.empty() ? -INFINITY : particles_.back().time; }
  // Keeps the first `n` frames of every collection and rewrites the .pvd files (atomically);
  // the next frame is numbered n (as in an uninterrupted run), unless the collections have
  // gaps from an older build, where numbering goes on after the highest listed file.
  void truncate(std::size_t n);
  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path pvd_path(const std::string& kind) const;  // kind: "particles", ...

 private:
  void renumber();  // next_ after the collections were loaded or cut
  std::filesystem::path dir_;
  std::string base_;
  VtkSeriesOptions opt_;
  std::size_t next_ = 0;
  std::vector<PvdEntry> particles_, contacts_, walls_, surfaces_;
  std::optional<WallFrame> last_walls_;
  std::string last_walls_file_;
};

// Read-back through VTK's own XML readers (vtkXMLUnstructuredGridReader for .vtu,
// vtkXMLPolyDataReader for .vtp), so tests and tools can check what ParaView will see
// without including VTK. Throws std::runtime_error if VTK cannot read the file.
struct VtkArray {
  std::string name;
  int components = 0;
  std::vector<std::string> component_names;  // empty when the file names none
  std::string type;                          // VTK's name of the value type, e.g. "double"
  std::vector<double> values;                // tuple-major: values[t * components + c]
};
struct VtkDataset {
  std::vector<Vec3d> points;
  std::vector<std::vector<std::int64_t>> cells;  // point ids of each cell (vertex/line/poly)
  std::vector<int> cell_types;                   // VTK cell type ids (1 vertex, 3 line, ...)
  std::vector<VtkArray> point_data, cell_data;
  const VtkArray* point_array(const std::string& name) const;
  const VtkArray* cell_array(const std::string& name) const;
};
VtkDataset read_vtk_xml(const std::filesystem::path& path);

}  // namespace grains::dem
