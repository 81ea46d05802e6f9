// grains library generate | export: random particle libraries from shape and size
// distributions (or resampled from a fitted library), and the flat CSV table of a library.
#include <iostream>
#include <sstream>

#include "commands.h"
#include "grains/library/generate.h"
#include "grains/library/library.h"
#include "grains/shape/output_file.h"
#include "grains/shape/validate.h"

namespace grains::cli {
namespace {

// "lo,hi" or a single value (a degenerate interval); names the option in errors.
library::Interval parse_interval(const std::string& text, const std::string& option) {
  std::string t = text;
  for (char& c : t)
    if (c == ',' || c == ':') c = ' ';
  std::istringstream in(t);
  double a = 0, b = 0;
  if (!(in >> a)) throw Exit(BadInput, option + " \"" + text + "\": expected LO,HI or a single number");
  if (!(in >> b)) b = a;
  std::string rest;
  if (in >> rest) throw Exit(BadInput, option + " \"" + text + "\": expected LO,HI or a single number");
  return {a, b};
}

struct GenerateArgs {
  std::string output, preset = "table2-poly", gsd, gsd_basis = "mass", from, id_prefix = "g";
  std::string e1, e2, ratio_y, ratio_z, length, eccentricity;
  std::vector<std::string> exclude;
  double count = 100;  // a double, so that -5 and 1e12 reach the range check, not a wrap-around
  std::uint64_t seed = 1;
  double diameter = 1.0;
  bool diameter_given = false;
};

// An upper bound of the peak memory per generated particle (the Particle, its JSON document
// and its text while the library is written), from `/usr/bin/time -f %M` on large -n, with
// a margin: refusing a count that would not fit costs nothing, running out of memory after
// minutes of work does.
constexpr std::uint64_t kBytesPerParticle = 6 * 1024;
constexpr std::uint64_t kMaxParticles = 1'000'000'000;

void run_generate(const GenerateArgs& a) {
  try {
    library::GenerateOptions o;
    o.count = validate::count(a.count, 1, kMaxParticles, "--count");
    validate::memory(validate::times(kBytesPerParticle, o.count), "--count", std::to_string(o.count));
    check_output_not_input(a.output, {a.from, a.gsd});
    o.seed = a.seed;
    o.id_prefix = a.id_prefix;
    o.shapes = library::shape_preset(a.preset);
    if (!a.e1.empty()) o.shapes.e1 = parse_interval(a.e1, "--e1");
    if (!a.e2.empty()) o.shapes.e2 = parse_interval(a.e2, "--e2");
    if (!a.ratio_y.empty()) o.shapes.ratio_y = parse_interval(a.ratio_y, "--ratio-y"), o.shapes.use_ratios = true;
    if (!a.ratio_z.empty()) o.shapes.ratio_z = parse_interval(a.ratio_z, "--ratio-z"), o.shapes.use_ratios = true;
    if (!a.length.empty()) o.shapes.length = parse_interval(a.length, "--length"), o.shapes.use_ratios = false;
    if (!a.eccentricity.empty()) o.shapes.eccentricity = parse_interval(a.eccentricity, "--eccentricity");
    if (!a.gsd.empty()) {
      if (a.diameter_given) throw Exit(BadInput, "give --gsd or --diameter, not both");
      o.sizes = library::read_sieve_curve(a.gsd, a.gsd_basis == "mass");
    } else {
      o.diameter = validate::number_in(a.diameter, validate::kDiameter, "--diameter");
    }
    library::Library source;
    if (!a.from.empty()) {
      source = library::read_library(a.from);
      o.resample_from = &source;
      o.exclude = a.exclude;
    } else if (!a.exclude.empty()) {
      throw Exit(BadInput, "--exclude needs --from (it names grains of the source library)");
    }
    library::Library lib = library::generate_library(o);
    if (!a.gsd.empty()) lib.info["sizes"]["file"] = a.gsd;
    if (!a.from.empty()) lib.info["resampled_from_file"] = a.from;
    else lib.info["preset"] = a.preset;
    if (lib.info.contains("likely_duplicates"))
      for (const auto& d : lib.info["likely_duplicates"])
        std::cerr << "warning: " << a.from << ": grains " << d[0].get<std::string>() << " and " << d[1].get<std::string>()
                  << " look like one stone fitted twice (volumes and principal moments within "
                  << 100 * library::kDuplicateTolerance
                  << " %); it is drawn twice as often as the other stones: --exclude one of them if so\n";
    try {
      library::write_library(lib, a.output);
    } catch (const library::LibraryError& e) {
      throw Exit(Failure, e.what());
    }
    double dmin = 1e300, dmax = 0;
    for (const auto& p : lib.particles) {
      const double d = library::equivalent_diameter(p.properties.volume);
      dmin = std::min(dmin, d), dmax = std::max(dmax, d);
    }
    std::cout << "wrote " << a.output << ": " << lib.particles.size() << " particles, equivalent diameters " << dmin
              << " .. " << dmax << "\n";
  } catch (const library::LibraryError& e) {
    throw Exit(BadInput, e.what());
  }
}

void run_export(const std::string& input, const std::string& output) {
  try {
    check_output_not_input(output, {input});
    const library::Library lib = library::read_library(input);
    try {
      library::export_csv(lib, output);
    } catch (const library::LibraryError& e) {
      throw Exit(Failure, e.what());
    }
    std::cout << "wrote " << output << ": " << lib.particles.size() << " rows\n";
  } catch (const library::LibraryError& e) {
    throw Exit(BadInput, e.what());
  }
}

void setup(CLI::App& sub) {
  sub.require_subcommand(1);
  auto* gen = sub.add_subcommand("generate", "random library from shape and size distributions");
  auto a = std::make_shared<GenerateArgs>();
  gen->add_option("-o,--output", a->output, "library to write (JSON)")->required();
  gen->add_option("-n,--count", a->count, "number of particles (default 100)");
  gen->add_option("--seed", a->seed, "random seed (default 1); same seed, same library");
  std::string presets;
  for (const auto& n : library::shape_preset_names()) presets += (presets.empty() ? "" : ", ") + n;
  gen->add_option("--preset", a->preset, "shape distribution (default table2-poly): " + presets);
  gen->add_option("--e1", a->e1, "e1 interval LO,HI (overrides the preset)");
  gen->add_option("--e2", a->e2, "e2 interval LO,HI");
  gen->add_option("--ratio-y", a->ratio_y, "elongation ly/lx interval LO,HI");
  gen->add_option("--ratio-z", a->ratio_z, "elongation lz/lx interval LO,HI");
  gen->add_option("--length", a->length, "axis lengths lx, ly, lz each in LO,HI (Table 1 style; replaces ratios)");
  gen->add_option("--eccentricity", a->eccentricity, "eccentricity interval LO,HI (eq. 37: r+ = l e, r- = l (1-e))");
  gen->add_option("--gsd", a->gsd, "grain size distribution: sieve-curve CSV (diameter_mm|diameter_m, percent_passing)");
  gen->add_option("--gsd-basis", a->gsd_basis, "the curve's percentages are by mass (default) or number")
      ->check(CLI::IsMember({"mass", "number"}));
  CLI::Option* diameter =
      gen->add_option("--diameter", a->diameter, "equivalent diameter of every particle (without --gsd; default 1)");
  gen->add_option("--from", a->from, "resample shapes from this (fitted) library instead of the distribution");
  gen->add_option("--exclude", a->exclude, "with --from: ids of source grains to leave out (comma-separated or repeated)")
      ->delimiter(',');
  gen->add_option("--id-prefix", a->id_prefix, "particle ids: PREFIX00001, ... (default g)");
  gen->callback([a, diameter] {
    a->diameter_given = diameter->count() > 0;
    run_generate(*a);
  });

  auto* exp = sub.add_subcommand("export", "write a library's flat table as CSV");
  auto in = std::make_shared<std::string>(), out = std::make_shared<std::string>();
  exp->add_option("library", *in, "library (JSON)")->required();
  exp->add_option("-o,--output", *out, "CSV table to write")->required();
  exp->callback([in, out] { run_export(*in, *out); });
}

const Registrar reg("library", "generate particle libraries, export them as CSV tables", setup);

}  // namespace
}  // namespace grains::cli
