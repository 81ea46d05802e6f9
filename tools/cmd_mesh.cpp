// grains mesh --shape "rx+,rx-,ry+,ry-,rz+,rz-,e1,e2" [--resolution N] -o FILE.{stl,ply,obj}
// grains mesh --library LIBRARY.json --id ID [--resolution N] -o FILE.{stl,ply,obj}
// A watertight triangulated surface of one shape. A library grain is posed in the scan's
// frame (pose.centre + pose.quaternion), so the mesh overlays the scan it was fitted to.
#include <iostream>

#include "commands.h"
#include "grains/library/library.h"
#include "grains/shape/mesh.h"
#include "grains/shape/output_file.h"
#include "grains/shape/validate.h"

namespace {

struct MeshOptions {
  std::string shape;  // --shape
  std::string library, id;  // --library, --id
  int resolution = 32;
  std::string output;
};

// Where the shape comes from: --shape (shape frame), or a library entry (posed in its scan).
struct Source {
  grains::PolySuperellipsoid shape;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // shape frame -> output frame
};

Source resolve_shape(const MeshOptions& o) {
  if (!o.shape.empty() && !o.library.empty())
    throw grains::cli::Exit(grains::cli::BadInput, "give either --shape or --library, not both");
  if (!o.library.empty()) {
    if (o.id.empty()) throw grains::cli::Exit(grains::cli::BadInput, "--library needs --id ID");
    grains::library::Library lib;
    try {
      lib = grains::library::read_library(o.library);
    } catch (const grains::library::LibraryError& e) {
      throw grains::cli::Exit(grains::cli::BadInput, e.what());
    }
    const auto* p = lib.find(o.id);
    if (!p) throw grains::cli::Exit(grains::cli::BadInput, o.library + ": no particle with id \"" + o.id + "\"");
    Source s{p->shape};
    s.pose.linear() = p->pose.orientation.normalized().toRotationMatrix();
    s.pose.translation() = p->pose.centre;
    return s;
  }
  if (!o.id.empty()) throw grains::cli::Exit(grains::cli::BadInput, "--id needs --library LIBRARY.json");
  if (o.shape.empty()) throw grains::cli::Exit(grains::cli::BadInput, "no shape given: use --shape or --library");
  return Source{grains::validate::parse_shape(o.shape, "--shape")};
}

void run(const MeshOptions& o) {
  if (o.resolution < 1 || o.resolution > 2048)
    throw grains::cli::Exit(grains::cli::BadInput,
                            "--resolution " + std::to_string(o.resolution) + " must lie in [1, 2048]");
  grains::MeshFormat format;
  try {
    format = grains::mesh_format_for(o.output);
  } catch (const grains::MeshFormatError& e) {
    throw grains::cli::Exit(grains::cli::BadInput, e.what());
  }
  // 24 N^2 vertices with normals and 48 N^2 triangles, plus the written copy: an upper bound.
  constexpr std::uint64_t kBytesPerResolution2 = 2048;
  grains::validate::memory(grains::validate::times(kBytesPerResolution2, std::uint64_t(o.resolution) * o.resolution),
                           "--resolution", std::to_string(o.resolution));
  grains::check_output_not_input(o.output, {o.library});
  const Source src = resolve_shape(o);
  auto mesh = grains::surface_mesh(src.shape, o.resolution);
  for (auto& v : mesh.vertices) v = src.pose * v;
  for (auto& n : mesh.normals) n = src.pose.linear() * n;
  try {
    grains::write_mesh(mesh, o.output, format);
  } catch (const std::runtime_error& e) {
    throw grains::cli::Exit(grains::cli::Failure, e.what());
  }
  std::cout << "wrote " << o.output << ": " << mesh.vertices.size() << " vertices, " << mesh.triangles.size()
            << " triangles\n";
}

void setup(CLI::App& sub) {
  auto o = std::make_shared<MeshOptions>();
  sub.add_option("--shape", o->shape, "rx+,rx-,ry+,ry-,rz+,rz-,e1,e2 (supported ranges: docs/shape.md)");
  sub.add_option("--library", o->library, "particle library (JSON): mesh one of its grains, posed in its scan");
  sub.add_option("--id", o->id, "id of the grain in --library");
  sub.add_option("--resolution", o->resolution,
                 "grid intervals per octant face side N (24 N^2 + 2 vertices, 48 N^2 triangles; default 32)");
  sub.add_option("-o,--output", o->output, "output file: .stl (binary), .ply (ASCII) or .obj")->required();
  sub.callback([o] { run(*o); });
}

const grains::cli::Registrar reg("mesh", "watertight triangulated surface of one shape (STL, PLY, OBJ)", &setup);

}  // namespace
