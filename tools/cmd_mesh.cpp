// grains mesh --shape "rx+,rx-,ry+,ry-,rz+,rz-,e1,e2" [--resolution N] -o FILE.{stl,ply,obj}
// A watertight triangulated surface of one shape.
//
// The shape comes from resolve_shape(): today only --shape; a shape library source
// (--library LIB --id ID) plugs in there without touching the rest.
#include <iostream>

#include "commands.h"
#include "grains/shape/mesh.h"

namespace {

struct MeshOptions {
  std::string shape;  // --shape
  int resolution = 32;
  std::string output;
};

// Where the shape comes from. Add other sources (e.g. a library entry) here.
grains::PolySuperellipsoid resolve_shape(const MeshOptions& o) {
  if (o.shape.empty()) throw grains::cli::Exit(grains::cli::BadInput, "no shape given: use --shape");
  return grains::PolySuperellipsoid::parse(o.shape);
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
  const auto shape = resolve_shape(o);
  const auto mesh = grains::surface_mesh(shape, o.resolution);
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
  sub.add_option("--shape", o->shape, "rx+,rx-,ry+,ry-,rz+,rz-,e1,e2 (radii > 0, 0 < e < 2)");
  sub.add_option("--resolution", o->resolution,
                 "grid intervals per octant face side N (24 N^2 + 2 vertices, 48 N^2 triangles; default 32)");
  sub.add_option("-o,--output", o->output, "output file: .stl (binary), .ply (ASCII) or .obj")->required();
  sub.callback([o] { run(*o); });
}

const grains::cli::Registrar reg("mesh", "watertight triangulated surface of one shape (STL, PLY, OBJ)", &setup);

}  // namespace
