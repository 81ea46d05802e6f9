// grains sample: a synthetic scan of a known shape (noisy, partial surface points, outliers)
// as ASCII PLY or XYZ, for tests, demos and data/scans.
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <random>
#include <sstream>

#include "commands.h"
#include "grains/fit/sample.h"
#include "grains/shape/output_file.h"
#include "grains/shape/random_rotation.h"
#include "grains/shape/validate.h"

namespace grains::cli {
namespace {

struct SampleArgs {
  std::string shape, output, centre = "0,0,0";
  double n = 2000;  // a double, so that -5 and 1e12 reach the range check
  double noise = 0, missing = 0, outliers = 0;
  std::uint64_t seed = 1;
  bool random_rotation = false;
};

Vec3 parse_vec3(const std::string& text, const char* option) {
  std::string t = text;
  for (char& c : t)
    if (c == ',') c = ' ';
  std::istringstream in(t);
  Vec3 v;
  std::string rest;
  if (!(in >> v.x() >> v.y() >> v.z()) || (in >> rest))
    throw Exit(BadInput, std::string(option) + " \"" + text + "\": expected X,Y,Z");
  for (int k = 0; k < 3; ++k) validate::coordinate(v[k], std::string(option) + "[" + std::to_string(k) + "]");
  return v;
}

// Peak bytes per sampled point: the point, the sampler's candidates and the text line.
constexpr std::uint64_t kBytesPerPoint = 256;

void run(const SampleArgs& a) {
  const PolySuperellipsoid shape = validate::parse_shape(a.shape, "--shape");
  const std::uint64_t n = validate::count(a.n, 1, 1'000'000'000, "--points");
  validate::memory(validate::times(kBytesPerPoint, n), "--points", std::to_string(n));
  validate::number_in(a.noise, {0, 1e3}, "--noise");
  if (!(a.missing >= 0 && a.missing < 1)) throw Exit(BadInput, "--missing must lie in [0, 1)");
  if (!(a.outliers >= 0 && a.outliers < 1)) throw Exit(BadInput, "--outliers must lie in [0, 1)");
  fit::SampleOptions o;
  o.n = n;
  o.noise = a.noise;
  o.missing = a.missing;
  o.outliers = a.outliers;
  o.seed = a.seed;
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  if (a.random_rotation) {
    // The project's one random rotation, from its own stream of the seed (the sampler's
    // noise keeps its draws).
    std::mt19937_64 g(a.seed ^ 0x9e3779b97f4a7c15ULL);
    q = random_rotation(g);
  }
  const Vec3 c = parse_vec3(a.centre, "--centre");
  const auto pts = fit::sample_surface(shape, c, q, o);
  const std::string ext = std::filesystem::path(a.output).extension().string();
  if (ext != ".ply" && ext != ".xyz") throw Exit(BadInput, a.output + ": output must end in .ply or .xyz");
  AtomicFile file(a.output);
  file.write([&](std::ostream& out) {
    out << std::setprecision(9);
    const std::string truth = a.shape + " centre " + a.centre + " quaternion " + std::to_string(q.w()) + "," +
                              std::to_string(q.x()) + "," + std::to_string(q.y()) + "," + std::to_string(q.z());
    if (ext == ".ply") {
      out << "ply\nformat ascii 1.0\ncomment grains sample: " << truth << "\nelement vertex " << pts.size()
          << "\nproperty double x\nproperty double y\nproperty double z\nend_header\n";
    } else {
      out << "# grains sample: " << truth << "\n";
    }
    for (const Vec3& p : pts) out << p.x() << " " << p.y() << " " << p.z() << "\n";
  });
  file.commit();
  std::cout << "wrote " << a.output << ": " << pts.size() << " points\n";
}

void setup(CLI::App& sub) {
  auto a = std::make_shared<SampleArgs>();
  sub.add_option("--shape", a->shape, "rx+,rx-,ry+,ry-,rz+,rz-,e1,e2")->required();
  sub.add_option("-o,--output", a->output, "FILE.ply or FILE.xyz (ASCII)")->required();
  sub.add_option("-n,--points", a->n, "points (default 2000)");
  sub.add_option("--noise", a->noise, "Gaussian noise per coordinate, fraction of the equivalent radius");
  sub.add_option("--missing", a->missing, "fraction of the extent along -z (world) left unscanned");
  sub.add_option("--outliers", a->outliers, "fraction of points replaced by uniform outliers");
  sub.add_option("--centre", a->centre, "X,Y,Z of the shape's centre (default 0,0,0)");
  sub.add_flag("--random-rotation", a->random_rotation, "pose the shape with a random rotation (from the seed)");
  sub.add_option("--seed", a->seed, "random seed (default 1)");
  sub.callback([a] { run(*a); });
}

const Registrar reg("sample", "write a synthetic scan (surface points) of a known shape", setup);

}  // namespace
}  // namespace grains::cli
