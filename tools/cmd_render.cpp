// grains render RUN_DIR [-o PNG] [--frame N] [--color-by ARRAY]: a PNG of one VTK frame of a
// run, every grain drawn as its true shape, with the walls (libdem/src/render; docs/output.md).
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <stdexcept>
#include <string>

#include "commands.h"
#include "grains/render/render.h"

namespace grains::cli {
namespace {

namespace fs = std::filesystem;

struct Args {
  std::string run_dir, out, size = "1200x900", color_by = "id";
  long frame = -1;
  int resolution = 0;
  bool no_walls = false, no_annotate = false, quiet = false;
};

void parse_size(const std::string& s, int& w, int& h) {
  const auto x = s.find('x');
  try {
    std::size_t a = 0, b = 0;
    if (x == std::string::npos) throw std::invalid_argument("");
    w = std::stoi(s.substr(0, x), &a);
    h = std::stoi(s.substr(x + 1), &b);
    if (a != x || b != s.size() - x - 1) throw std::invalid_argument("");
  } catch (const std::logic_error&) {
    throw Exit(BadInput, "--size '" + s + "': expected WIDTHxHEIGHT in pixels, e.g. 1200x900");
  }
}

void run(const Args& a) {
  render::RenderOptions o;
  parse_size(a.size, o.width, o.height);
  o.frame = a.frame;
  o.color_by = a.color_by;
  o.resolution = a.resolution;
  o.walls = !a.no_walls;
  o.annotate = !a.no_annotate;
  try {
    const render::RenderResult r = render::render_run(a.run_dir, a.out, o);
    if (!a.quiet)
      std::cout << r.png.string() << ": frame " << r.frame << " of " << r.frames << " (t = " << r.time << " s), "
                << r.grains << " grains, " << r.triangles << " triangles (resolution " << r.resolution
                << "), colour " << a.color_by << " in [" << r.value_min << ", " << r.value_max << "], display "
                << r.display << "\n";
  } catch (const render::RenderInputError& e) {
    throw Exit(BadInput, e.what());
  } catch (const std::runtime_error& e) {
    throw Exit(Failure, e.what());
  }
}

void setup(CLI::App& sub) {
  auto a = std::make_shared<Args>();
  sub.add_option("RUN_DIR", a->run_dir, "run folder (its vtk/particles.pvd), or the vtk folder itself")->required();
  sub.add_option("-o,--output", a->out, "PNG to write (default RUN_DIR/render_NNNNNN.png, NNNNNN the frame)");
  sub.add_option("--frame", a->frame, "frame of particles.pvd, 0 = first; negative counts from the end (default -1: the last)");
  sub.add_option("--color-by", a->color_by,
                 "particle array: id (a colour per grain), velocity, coordination, force, angular_velocity, "
                 "bounding_radius, ...; vectors by magnitude, NAME:x|y|z|N for one component");
  sub.add_option("--size", a->size, "picture size WIDTHxHEIGHT in pixels (default 1200x900)");
  sub.add_option("--resolution", a->resolution,
                 "surface-mesh resolution per grain (48 N^2 triangles); default 0 = automatic, 2 to 8");
  sub.add_flag("--no-walls", a->no_walls, "leave the walls out");
  sub.add_flag("--no-annotate", a->no_annotate, "no caption and no colour bar");
  sub.add_flag("-q,--quiet", a->quiet, "print nothing on success");
  sub.callback([a] { run(*a); });
}

const Registrar reg("render", "draw a run's VTK frame (true grain shapes, walls) as a PNG, offscreen", &setup);

}  // namespace
}  // namespace grains::cli
