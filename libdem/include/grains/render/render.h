// Offscreen pictures of a run folder's VTK frames (`grains render`, docs/output.md): every
// grain drawn as its true poly-superellipsoid surface (grains::surface_mesh in its pose),
// the walls (plane walls as a cut-away box: the far faces opaque, every edge outlined; mesh
// walls translucent), coloured by a particle array, written as a PNG through VTK's OpenGL
// renderer.
//
// Debian's VTK renders through X11 (GLX) only, so a picture needs an X display: the
// current $DISPLAY when it answers and has GLX, else a private Xvfb started for the call
// (XDisplay below). Mesa's software GL (libgl1-mesa-dri) draws into it.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace grains::render {

// Bad input: a missing run folder, no frames, a frame out of range, an unknown array, an
// output path that is one of the inputs. The message names the path, value or key.
class RenderInputError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct RenderOptions {
  int width = 1200, height = 900;  // pixels
  // Frame number in particles.pvd (0 = first); negative counts from the end (-1 = last).
  long frame = -1;
  // A particle point array: "id" (each grain its own colour), a scalar array, or a vector
  // array by its magnitude; "NAME:x" / ":y" / ":z" / ":N" picks one component.
  std::string color_by = "id";
  // Surface-mesh resolution per grain (grains::surface_mesh: 48 N^2 triangles); 0 picks
  // the finest N in [2, 8] that keeps the whole picture under about two million triangles.
  int resolution = 0;
  bool walls = true;
  bool annotate = true;  // colour bar and a caption (run, frame, time, grain count)
};

struct RenderResult {
  std::filesystem::path png;
  std::size_t frame = 0, frames = 0;  // the frame drawn, of how many
  double time = 0;
  std::size_t grains = 0, triangles = 0;
  int resolution = 0;
  double value_min = 0, value_max = 0;  // the colour range (id: the id range)
  std::string display;                  // the X display drawn on, e.g. ":0" or ":12 (Xvfb)"
};

// The particles.pvd of a run folder: RUN_DIR/vtk/particles.pvd, or RUN_DIR/particles.pvd
// when RUN_DIR is the vtk folder itself. Throws RenderInputError when there is none.
std::filesystem::path find_particles_pvd(const std::filesystem::path& run_dir);

// Draws the frame and writes `png` (empty: RUN_DIR/render_NNNNNN.png, NNNNNN the frame) atomically (a temporary beside it, then a rename; a
// failure leaves no file and an existing one untouched). Throws RenderInputError for bad
// input, std::runtime_error when the picture cannot be made (no display, no OpenGL).
RenderResult render_run(const std::filesystem::path& run_dir, const std::filesystem::path& png,
                        const RenderOptions& options = {});

// An 8-bit RGB picture read back through VTK's PNG reader (tests, statistics of a
// picture). Rows run bottom to top, as VTK stores them. Throws std::runtime_error naming the
// file when it is not a readable PNG.
struct Image {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // width * height * 3
};
Image read_png(const std::filesystem::path& path);

// An X display for VTK for the lifetime of the object. Uses $DISPLAY when it can be opened
// and offers GLX (holding a connection open meanwhile, so that a server which resets when
// its last client leaves does not reset under VTK); otherwise starts `Xvfb -displayfd` (PATH, or $GRAINS_XVFB) on a free
// display number, points $DISPLAY at it, and on destruction stops it (SIGTERM) and restores
// $DISPLAY. The server is started with PR_SET_PDEATHSIG, so it also goes when the caller is
// killed. Throws std::runtime_error (what to install) when neither works.
class XDisplay {
 public:
  XDisplay();
  ~XDisplay();
  XDisplay(const XDisplay&) = delete;
  XDisplay& operator=(const XDisplay&) = delete;
  const std::string& name() const { return name_; }
  bool started_xvfb() const { return pid_ > 0; }

 private:
  std::string name_;
  std::optional<std::string> old_display_;
  void* held_ = nullptr;  // Display*: the probe's connection to $DISPLAY, open while in use
  int pid_ = -1;
};

}  // namespace grains::render
