// render_run: a run folder's frame as a PNG (see grains/render/render.h).
#include "grains/render/render.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <sstream>

#include <Eigen/Geometry>

#include <vtkActor.h>
#include <vtkAutoInit.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkColorTransferFunction.h>
#include <vtkCommand.h>
#include <vtkDoubleArray.h>
#include <vtkLightKit.h>
#include <vtkMath.h>
#include <vtkNew.h>
#include <vtkImageData.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include "grains/shape/output_file.h"
#include "grains/demio/vtk_output.h"
#include "grains/shape/mesh.h"

// The object factories that make vtkRenderWindow an X/OpenGL window and give text a font:
// without them New() returns abstract objects that draw nothing.
VTK_MODULE_INIT(vtkRenderingOpenGL2);
VTK_MODULE_INIT(vtkRenderingFreeType);

namespace grains::render {

namespace fs = std::filesystem;
using dem::VtkArray;
using dem::VtkDataset;

namespace {

constexpr double kBackground[3] = {0.96, 0.96, 0.97};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

// Collects VTK's error messages (instead of its stderr window) so a failure becomes one
// exception.
void on_error(vtkObject*, unsigned long, void* client, void* call) {
  auto* msg = static_cast<std::string*>(client);
  if (!msg->empty()) *msg += "; ";
  *msg += call ? static_cast<const char*>(call) : "unknown VTK error";
}

struct ErrorTrap {
  std::string errors;
  vtkNew<vtkCallbackCommand> cb;
  ErrorTrap() {
    cb->SetCallback(on_error);
    cb->SetClientData(&errors);
  }
  void watch(vtkObject* o) { o->AddObserver(vtkCommand::ErrorEvent, cb); }
};

VtkDataset read(const fs::path& p) {
  try {
    return dem::read_vtk_xml(p);
  } catch (const std::runtime_error& e) {
    throw RenderInputError(e.what());
  }
}

// The per-grain colour values: one per particle, from array `spec` ("NAME" or "NAME:C").
struct Colouring {
  std::string title;
  bool by_id = false;
  std::vector<double> value;
};

Colouring colouring(const VtkDataset& ds, const std::string& spec, const fs::path& file) {
  Colouring c;
  std::string name = spec, comp;
  if (const auto colon = spec.find(':'); colon != std::string::npos) {
    name = spec.substr(0, colon);
    comp = lower(spec.substr(colon + 1));
  }
  const VtkArray* a = ds.point_array(name);
  if (!a) {
    std::vector<std::string> names;
    for (const auto& p : ds.point_data) names.push_back(p.name);
    throw RenderInputError("--color-by '" + spec + "': " + file.string() + " has no point array '" + name +
                           "' (it has: " + join(names) + ")");
  }
  const std::size_t n = ds.points.size(), k = static_cast<std::size_t>(a->components);
  c.value.resize(n);
  c.by_id = name == "id" && comp.empty();
  if (!comp.empty()) {
    std::size_t idx = k;
    if (comp == "x" || comp == "y" || comp == "z") idx = static_cast<std::size_t>(comp[0] - 'x');
    else if (!comp.empty() && comp.find_first_not_of("0123456789") == std::string::npos) idx = std::stoul(comp);
    for (std::size_t j = 0; j < a->component_names.size() && idx == k; ++j)
      if (lower(a->component_names[j]) == comp) idx = j;
    if (comp == "magnitude") {
      comp.clear();
    } else if (idx >= k) {
      throw RenderInputError("--color-by '" + spec + "': array '" + name + "' has " + std::to_string(k) +
                             " component(s); '" + comp + "' is none of them (x, y, z, 0.." +
                             std::to_string(k - 1) + " or magnitude)");
    } else {
      for (std::size_t i = 0; i < n; ++i) c.value[i] = a->values[i * k + idx];
      c.title = name + " " + (idx < a->component_names.size() && !a->component_names[idx].empty()
                                  ? a->component_names[idx]
                                  : std::string(1, idx < 3 ? static_cast<char>('x' + idx) : '?'));
      return c;
    }
  }
  if (k > 3)
    throw RenderInputError("--color-by '" + spec + "': array '" + name + "' has " + std::to_string(k) +
                           " components; pick one as " + name + ":N");
  for (std::size_t i = 0; i < n; ++i) {
    double s = 0;
    for (std::size_t j = 0; j < k; ++j) s += a->values[i * k + j] * a->values[i * k + j];
    c.value[i] = k == 1 ? a->values[i] : std::sqrt(s);
  }
  c.title = k == 1 ? name : "|" + name + "|";
  return c;
}

// A perceptually ordered map (viridis' end points and three between), readable in grey.
vtkNew<vtkColorTransferFunction> colour_map(double lo, double hi) {
  vtkNew<vtkColorTransferFunction> f;
  const double v[5][3] = {{0.267, 0.005, 0.329}, {0.229, 0.322, 0.546}, {0.128, 0.567, 0.551},
                          {0.369, 0.789, 0.383}, {0.993, 0.906, 0.144}};
  for (int i = 0; i < 5; ++i) f->AddRGBPoint(lo + (hi - lo) * i / 4.0, v[i][0], v[i][1], v[i][2]);
  return f;
}

// Each id its own colour, neighbours far apart in hue (golden-ratio steps), so touching
// grains are told apart.
std::array<unsigned char, 3> id_colour(double id) {
  const double h = std::fmod(std::fabs(id) * 0.6180339887498949 + 0.13, 1.0);
  const double s = 0.55 + 0.25 * std::fmod(std::fabs(id) * 0.37, 1.0);
  double rgb[3];
  vtkMath::HSVToRGB(h, s, 0.92, rgb, rgb + 1, rgb + 2);
  return {static_cast<unsigned char>(std::lround(255 * rgb[0])), static_cast<unsigned char>(std::lround(255 * rgb[1])),
          static_cast<unsigned char>(std::lround(255 * rgb[2]))};
}

struct Grains {
  vtkNew<vtkPolyData> poly;
  std::size_t triangles = 0;
  double bounds[6] = {HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL};
};

void build_grains(const VtkDataset& ds, const fs::path& file, const Colouring& col, int res, Grains& g) {
  const VtkArray* shape = ds.point_array("shape");
  const VtkArray* quat = ds.point_array("quaternion");
  if (!shape || shape->components != 8 || !quat || quat->components != 4)
    throw RenderInputError(file.string() + ": needs the point arrays 'shape' (8 components) and 'quaternion' (4) "
                           "of a grains particles file");
  const std::size_t n = ds.points.size();
  std::map<std::array<double, 8>, TriangleMesh> meshes;  // grains of a library share shapes
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  vtkNew<vtkDoubleArray> nrm;
  nrm->SetNumberOfComponents(3);
  nrm->SetName("normal");
  vtkNew<vtkCellArray> tris;
  vtkNew<vtkDoubleArray> scal;
  scal->SetName("value");
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetNumberOfComponents(3);
  rgb->SetName("colour");
  for (std::size_t i = 0; i < n; ++i) {
    std::array<double, 8> p;
    std::copy_n(shape->values.begin() + static_cast<std::ptrdiff_t>(8 * i), 8, p.begin());
    auto it = meshes.find(p);
    if (it == meshes.end()) {
      try {
        it = meshes.emplace(p, surface_mesh(PolySuperellipsoid::from_params(p), res)).first;
      } catch (const std::invalid_argument& e) {
        throw RenderInputError(file.string() + ": particle " + std::to_string(i) + ": shape " + e.what());
      }
    }
    const TriangleMesh& m = it->second;
    const double* q = &quat->values[4 * i];
    // Normalised: the integrator's quaternions drift slightly from unit length.
    const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
    const Eigen::Vector3d c(ds.points[i][0], ds.points[i][1], ds.points[i][2]);
    const vtkIdType base = pts->GetNumberOfPoints();
    const auto colour = id_colour(col.value[i]);
    for (std::size_t v = 0; v < m.vertices.size(); ++v) {
      const Eigen::Vector3d w = c + R * m.vertices[v], wn = R * m.normals[v];
      for (int r = 0; r < 3; ++r) {
        g.bounds[2 * r] = std::min(g.bounds[2 * r], w[r]);
        g.bounds[2 * r + 1] = std::max(g.bounds[2 * r + 1], w[r]);
      }
      pts->InsertNextPoint(w.data());
      nrm->InsertNextTuple(wn.data());
      if (col.by_id)
        rgb->InsertNextTypedTuple(colour.data());
      else
        scal->InsertNextValue(col.value[i]);
    }
    for (const auto& t : m.triangles) {
      const vtkIdType ids[3] = {base + t[0], base + t[1], base + t[2]};
      tris->InsertNextCell(3, ids);
    }
    g.triangles += m.triangles.size();
  }
  g.poly->SetPoints(pts);
  g.poly->SetPolys(tris);
  g.poly->GetPointData()->SetNormals(nrm);
  if (col.by_id)
    g.poly->GetPointData()->SetScalars(rgb);
  else
    g.poly->GetPointData()->SetScalars(scal);
}

// The walls file of the particles frame: the entry of walls.pvd with the same time (walls
// that did not change point at an earlier file, but every frame has its entry).
std::optional<fs::path> walls_file(const fs::path& dir, double time, std::size_t index) {
  const fs::path pvd = dir / "walls.pvd";
  if (!fs::is_regular_file(pvd)) return std::nullopt;
  std::vector<dem::PvdEntry> w;
  try {
    w = dem::read_pvd(pvd);
  } catch (const std::runtime_error& e) {
    throw RenderInputError(e.what());
  }
  for (const auto& e : w)
    if (e.time == time) return dir / e.file;
  if (index < w.size()) return dir / w[index].file;
  return std::nullopt;
}

struct Walls {
  vtkNew<vtkPolyData> planes, outline, meshes;
  double bounds[6] = {HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL};
  bool any = false;
};

void build_walls(const VtkDataset& ds, Walls& w) {
  const VtkArray* kind = ds.cell_array("wall_kind");
  vtkNew<vtkPoints> pts;
  pts->SetDataTypeToDouble();
  for (const auto& p : ds.points) {
    pts->InsertNextPoint(p.data());
    for (int r = 0; r < 3; ++r) {
      w.bounds[2 * r] = std::min(w.bounds[2 * r], p[r]);
      w.bounds[2 * r + 1] = std::max(w.bounds[2 * r + 1], p[r]);
    }
  }
  vtkNew<vtkCellArray> planes, lines, tris;
  for (std::size_t c = 0; c < ds.cells.size(); ++c) {
    const auto& cell = ds.cells[c];
    const bool mesh = kind && c < kind->values.size() ? kind->values[c] == 1 : cell.size() == 3;
    std::vector<vtkIdType> ids(cell.begin(), cell.end());
    (mesh ? tris : planes)->InsertNextCell(static_cast<vtkIdType>(ids.size()), ids.data());
    if (!mesh)
      for (std::size_t k = 0; k < ids.size(); ++k) {
        const vtkIdType e[2] = {ids[k], ids[(k + 1) % ids.size()]};
        lines->InsertNextCell(2, e);
      }
  }
  w.any = !ds.cells.empty();
  for (vtkPolyData* p : {w.planes.Get(), w.outline.Get(), w.meshes.Get()}) p->SetPoints(pts);
  w.planes->SetPolys(planes);
  w.outline->SetLines(lines);
  w.meshes->SetPolys(tris);
}

vtkNew<vtkActor> actor_of(vtkPolyData* data, vtkScalarsToColors* lut = nullptr, bool direct = false) {
  vtkNew<vtkPolyDataMapper> m;
  m->SetInputData(data);
  if (lut) {
    m->SetLookupTable(lut);
    m->SetScalarModeToUsePointData();
    m->UseLookupTableScalarRangeOn();
    m->ScalarVisibilityOn();
  } else if (direct) {
    m->SetColorModeToDirectScalars();
    m->ScalarVisibilityOn();
  } else {
    m->ScalarVisibilityOff();
  }
  vtkNew<vtkActor> a;
  a->SetMapper(m);
  return a;
}

std::string format_time(double t) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.4g s", t);
  return buf;
}

}  // namespace

fs::path find_particles_pvd(const fs::path& run_dir) {
  if (!fs::exists(run_dir)) throw RenderInputError(run_dir.string() + ": no such run folder");
  if (!fs::is_directory(run_dir)) throw RenderInputError(run_dir.string() + ": not a folder (give the run folder)");
  for (const fs::path& p : {run_dir / "vtk" / "particles.pvd", run_dir / "particles.pvd"})
    if (fs::is_regular_file(p)) return p;
  throw RenderInputError(run_dir.string() + ": no VTK frames (neither vtk/particles.pvd nor particles.pvd; "
                                            "run the scene with [output] vtk_every > 0)");
}

Image read_png(const fs::path& path) {
  if (!fs::is_regular_file(path)) throw std::runtime_error(path.string() + ": no such file");
  vtkNew<vtkPNGReader> reader;
  if (!reader->CanReadFile(path.string().c_str())) throw std::runtime_error(path.string() + ": not a PNG file");
  ErrorTrap trap;
  trap.watch(reader);
  reader->SetFileName(path.string().c_str());
  reader->Update();
  vtkImageData* im = reader->GetOutput();
  if (!trap.errors.empty() || !im) throw std::runtime_error(path.string() + ": " + trap.errors);
  int dims[3];
  im->GetDimensions(dims);
  const int comps = im->GetNumberOfScalarComponents();
  if (im->GetScalarType() != VTK_UNSIGNED_CHAR || comps < 1)
    throw std::runtime_error(path.string() + ": not an 8-bit picture");
  Image out;
  out.width = dims[0];
  out.height = dims[1];
  out.rgb.resize(static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]) * 3);
  const auto* p = static_cast<const unsigned char*>(im->GetScalarPointer());
  for (std::size_t i = 0, n = out.rgb.size() / 3; i < n; ++i)
    for (int c = 0; c < 3; ++c) out.rgb[3 * i + static_cast<std::size_t>(c)] = p[i * static_cast<std::size_t>(comps) + static_cast<std::size_t>(comps >= 3 ? c : 0)];
  return out;
}

RenderResult render_run(const fs::path& run_dir, const fs::path& png_in, const RenderOptions& o) {
  if (o.width < 16 || o.height < 16 || o.width > 4096 || o.height > 4096)
    throw RenderInputError("picture size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                           ": each side must be 16 to 4096 pixels");
  if (o.resolution < 0 || o.resolution > 64)
    throw RenderInputError("--resolution " + std::to_string(o.resolution) + ": expected 1 to 64 (0: automatic)");
  const fs::path pvd = find_particles_pvd(run_dir);
  const fs::path dir = pvd.parent_path();
  std::vector<dem::PvdEntry> frames;
  try {
    frames = dem::read_pvd(pvd);
  } catch (const std::runtime_error& e) {
    throw RenderInputError(e.what());
  }
  if (frames.empty()) throw RenderInputError(pvd.string() + ": lists no frames");
  const long nf = static_cast<long>(frames.size());
  const long fi = o.frame < 0 ? nf + o.frame : o.frame;
  if (fi < 0 || fi >= nf)
    throw RenderInputError("--frame " + std::to_string(o.frame) + ": " + pvd.string() + " has " + std::to_string(nf) +
                           " frame(s), 0 to " + std::to_string(nf - 1) + " (negative counts from the end)");
  const dem::PvdEntry& entry = frames[static_cast<std::size_t>(fi)];
  fs::path png = png_in;
  if (png.empty()) {
    // Beside the frames' folder, named after the frame: renders of several frames do not
    // overwrite each other.
    char name[64];
    std::snprintf(name, sizeof name, "render_%06ld.png", fi);
    png = (dir.filename() == "vtk" ? dir.parent_path() : dir) / name;
  }
  if (lower(png.extension().string()) != ".png")
    throw RenderInputError(png.string() + ": the output must be a .png file");
  const fs::path vtu = dir / entry.file;
  const auto wfile = o.walls ? walls_file(dir, entry.time, static_cast<std::size_t>(fi)) : std::nullopt;

  // The picture must not replace what it is drawn from.
  std::error_code ec;
  const fs::path out_abs = fs::weakly_canonical(png, ec);
  for (const fs::path& in : {pvd, vtu, wfile.value_or(fs::path())}) {
    if (in.empty()) continue;
    if (fs::weakly_canonical(in, ec) == out_abs)
      throw RenderInputError(png.string() + ": the output is one of the input files (" + in.string() + ")");
  }

  const VtkDataset ds = read(vtu);
  const Colouring col = colouring(ds, o.color_by, vtu);
  const std::size_t n = ds.points.size();
  int res = o.resolution;
  if (res == 0)
    res = std::clamp(static_cast<int>(std::sqrt(2e6 / (48.0 * std::max<std::size_t>(n, 1)))), 2, 8);

  RenderResult r;
  r.png = png;
  r.frame = static_cast<std::size_t>(fi);
  r.frames = frames.size();
  r.time = entry.time;
  r.grains = n;
  r.resolution = res;

  Grains g;
  build_grains(ds, vtu, col, res, g);
  r.triangles = g.triangles;
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (double v : col.value)
    if (std::isfinite(v)) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  if (!(lo <= hi)) lo = hi = 0;
  r.value_min = lo;
  r.value_max = hi;
  // A constant array (a settled packing's velocity) still maps to one colour of the bar.
  const double span = hi - lo > 0 ? hi - lo : std::max(std::fabs(hi), 1.0) * 1e-6;
  auto lut = colour_map(lo, lo + span);

  Walls w;
  if (wfile) build_walls(read(*wfile), w);

  // Camera bounds: the grains, widened to a wall side only where it is close to them, so
  // a tall container with a shallow packing does not shrink the grains to a strip.
  double b[6];
  std::copy(g.bounds, g.bounds + 6, b);
  if (n == 0)
    for (int k = 0; k < 6; ++k) b[k] = w.any ? w.bounds[k] : (k % 2 ? 1 : 0);
  double full[6];
  std::copy(b, b + 6, full);
  if (w.any)
    for (int a = 0; a < 3; ++a) {
      const double s = std::max(g.bounds[2 * a + 1] - g.bounds[2 * a], 1e-12);
      if (n > 0 && w.bounds[2 * a] < b[2 * a] && w.bounds[2 * a] >= b[2 * a] - 0.25 * s) b[2 * a] = w.bounds[2 * a];
      if (n > 0 && w.bounds[2 * a + 1] > b[2 * a + 1] && w.bounds[2 * a + 1] <= b[2 * a + 1] + 0.25 * s)
        b[2 * a + 1] = w.bounds[2 * a + 1];
      full[2 * a] = std::min(full[2 * a], w.bounds[2 * a]);
      full[2 * a + 1] = std::max(full[2 * a + 1], w.bounds[2 * a + 1]);
    }

  XDisplay display;
  r.display = display.name() + (display.started_xvfb() ? " (Xvfb)" : "");
  ErrorTrap trap;

  vtkNew<vtkRenderer> ren;
  ren->SetBackground(kBackground[0], kBackground[1], kBackground[2]);
  // No FXAA: with Mesa under Xvfb it leaves only the 2D overlay on a black frame.
  vtkNew<vtkRenderWindow> win;
  trap.watch(win);
  win->SetOffScreenRendering(1);
  win->SetSize(o.width, o.height);
  win->AddRenderer(ren);
  if (!win->SupportsOpenGL())
    throw std::runtime_error("no OpenGL 3.2 on X display " + r.display +
                             " (Mesa's software GL is libgl1-mesa-dri)" + (trap.errors.empty() ? "" : ": " + trap.errors));

  auto grains = actor_of(g.poly, col.by_id ? nullptr : lut.Get(), col.by_id);
  grains->GetProperty()->SetInterpolationToGouraud();
  grains->GetProperty()->SetSpecular(0.25);
  grains->GetProperty()->SetSpecularPower(30);
  ren->AddActor(grains);
  if (w.any) {
    // The box seen from outside: faces wound towards the particles are back faces from
    // the camera on the near side, so culling them opens the box and keeps the far walls
    // as a backdrop.
    auto planes = actor_of(w.planes);
    planes->GetProperty()->SetColor(0.80, 0.81, 0.84);
    planes->GetProperty()->BackfaceCullingOn();
    planes->GetProperty()->SetAmbient(0.3);
    ren->AddActor(planes);
    auto outline = actor_of(w.outline);
    outline->GetProperty()->SetColor(0.25, 0.25, 0.3);
    outline->GetProperty()->SetLineWidth(1.5);
    outline->GetProperty()->LightingOff();
    ren->AddActor(outline);
    auto meshes = actor_of(w.meshes);
    meshes->GetProperty()->SetColor(0.55, 0.65, 0.8);
    meshes->GetProperty()->SetOpacity(0.3);
    ren->AddActor(meshes);
  }
  vtkNew<vtkLightKit> lights;
  lights->AddLightsToRenderer(ren);

  if (o.annotate) {
    std::ostringstream cap;
    // The run folder with its parent: run folders are often all called "run".
    fs::path where = fs::absolute(run_dir).lexically_normal();
    if (where.filename().empty()) where = where.parent_path();
    const std::string name = (where.parent_path().filename() / where.filename()).string();
    cap << name << "   frame " << fi << " of " << nf
        << "   t = " << format_time(entry.time) << "   " << n << " grains   colour: "
        << (col.by_id ? std::string("id") : col.title);
    vtkNew<vtkTextActor> text;
    text->SetInput(cap.str().c_str());
    text->GetTextProperty()->SetFontSize(std::max(12, o.height / 45));
    text->GetTextProperty()->SetColor(0.1, 0.1, 0.12);
    text->SetDisplayPosition(std::max(8, o.width / 100), o.height - std::max(12, o.height / 45) - std::max(8, o.height / 80));
    ren->AddActor2D(text);
    if (!col.by_id) {
      vtkNew<vtkScalarBarActor> bar;
      bar->SetLookupTable(lut);
      bar->SetTitle(col.title.c_str());
      bar->SetNumberOfLabels(5);
      bar->SetLabelFormat("%-#8.3g");
      bar->GetTitleTextProperty()->SetColor(0.1, 0.1, 0.12);
      bar->GetLabelTextProperty()->SetColor(0.1, 0.1, 0.12);
      bar->GetTitleTextProperty()->ShadowOff();
      bar->GetLabelTextProperty()->ShadowOff();
      bar->GetTitleTextProperty()->ItalicOff();
      bar->GetLabelTextProperty()->ItalicOff();
      bar->SetPosition(0.88, 0.12);
      bar->SetWidth(0.1);
      bar->SetHeight(0.7);
      ren->AddActor2D(bar);
    }
  }

  // Looking down at the grains from a front-right corner, z up.
  vtkCamera* cam = ren->GetActiveCamera();
  const double c[3] = {0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0] + 1.0, c[1] - 1.7, c[2] + 1.0);
  cam->SetViewUp(0, 0, 1);
  cam->SetViewAngle(30);
  ren->ResetCamera(b);
  cam->Zoom(1.05);
  ren->ResetCameraClippingRange(full);

  win->Render();
  if (!trap.errors.empty()) throw std::runtime_error("rendering failed on display " + r.display + ": " + trap.errors);
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(win);
  grab->ReadFrontBufferOff();
  grab->SetInputBufferTypeToRGB();
  grab->Update();

  if (!png.parent_path().empty()) {
    fs::create_directories(png.parent_path(), ec);
    if (ec) throw std::runtime_error(png.parent_path().string() + ": cannot create: " + ec.message());
  }
  AtomicFile tmp(png.string());
  vtkNew<vtkPNGWriter> writer;
  trap.watch(writer);
  writer->SetInputConnection(grab->GetOutputPort());
  writer->SetFileName(tmp.temp().c_str());
  writer->Write();
  if (!trap.errors.empty() || !fs::is_regular_file(tmp.temp()) || fs::file_size(tmp.temp(), ec) == 0)
    throw std::runtime_error("cannot write " + png.string() + (trap.errors.empty() ? "" : ": " + trap.errors));
  tmp.commit();
  return r;
}

}  // namespace grains::render
