// grains plot RUN_DIR... [-o OUT_DIR]: PNG figures of the CSV time series of one or more
// runs, drawn by gnuplot. Generic on purpose: it reads each CSV's header and plots the column
// groups it recognises (energies, coordination, void ratio, wall stresses and positions),
// every other column against the first, and, when the columns are there, the triaxial
// figures of the paper (Fig. 25: q/p and volumetric strain against axial strain; Fig. 26:
// mean normal force and coordination number against axial strain). Several runs go on the
// same figures, one line per run, the legend naming the run folder. Each PNG gets its .gp
// script next to it, so `gnuplot NAME.gp` remakes the figure (from the run's CSV files).
// The scripts name the CSV files relative to their own folder (and change into it), so a
// plots folder stays valid when the results are moved, committed or cloned elsewhere.
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "commands.h"
#include "grains/shape/output_file.h"

extern char** environ;

namespace grains::cli {
namespace {

namespace fs = std::filesystem;

struct Csv {
  fs::path path;            // absolute
  std::string run;          // legend name: the run folder's name
  std::vector<std::string> columns;
  std::size_t skip = 0;     // physical lines up to and including the header (gnuplot `skip`)
  std::size_t rows = 0;
  std::vector<bool> finite;  // per column: has at least one finite value
  std::vector<double> lo, hi;  // per column: range of the finite values
  std::set<double> stages;     // distinct values of a column named "stage" (histograms)

  std::optional<std::size_t> find(const std::string& name) const {
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == name) return i;
    return std::nullopt;
  }
};

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(trim(cur));
  return out;
}

bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);  // accepts nan and inf, which a diverged run may write
  return end == s.c_str() + s.size();
}

// Reads and validates one CSV: a header of unique non-empty names, then rows of numbers
// with as many fields as the header. '#' lines and blank lines are comments.
Csv read_csv(const fs::path& path, const std::string& run) {
  std::ifstream in(path);
  if (!in) throw Exit(BadInput, path.string() + ": cannot open");
  Csv csv;
  csv.path = fs::absolute(path).lexically_normal();
  csv.run = run;
  std::string line;
  std::size_t lineno = 0;
  bool have_header = false;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    auto fields = split(t);
    if (!have_header) {
      std::set<std::string> seen;
      for (auto& f : fields) {
        if (f.size() >= 2 && f.front() == '"' && f.back() == '"') f = f.substr(1, f.size() - 2);
        if (f.empty())
          throw Exit(BadInput, path.string() + ":" + std::to_string(lineno) + ": empty column name in the header");
        if (!seen.insert(f).second)
          throw Exit(BadInput, path.string() + ":" + std::to_string(lineno) + ": column '" + f + "' appears twice");
        double dummy;
        if (parse_number(f, dummy))
          throw Exit(BadInput, path.string() + ":" + std::to_string(lineno) +
                                   ": the first line must be a header of column names, found the number '" + f + "'");
      }
      if (fields.size() < 2)
        throw Exit(BadInput, path.string() + ":" + std::to_string(lineno) + ": a header with at least two columns expected");
      csv.columns = fields;
      csv.skip = lineno;
      csv.finite.assign(fields.size(), false);
      csv.lo.assign(fields.size(), HUGE_VAL);
      csv.hi.assign(fields.size(), -HUGE_VAL);
      have_header = true;
      continue;
    }
    if (fields.size() != csv.columns.size())
      throw Exit(BadInput, path.string() + ":" + std::to_string(lineno) + ": " + std::to_string(fields.size()) +
                               " fields, the header has " + std::to_string(csv.columns.size()));
    for (std::size_t i = 0; i < fields.size(); ++i) {
      double v;
      if (!parse_number(fields[i], v))
        throw Exit(BadInput, path.string() + ":" + std::to_string(lineno) + ": column '" + csv.columns[i] + "': '" +
                                 fields[i] + "' is not a number");
      if (std::isfinite(v)) {
        csv.finite[i] = true;
        csv.lo[i] = std::min(csv.lo[i], v);
        csv.hi[i] = std::max(csv.hi[i], v);
        if (csv.columns[i] == "stage" && csv.stages.size() < 64) csv.stages.insert(v);
      }
    }
    ++csv.rows;
  }
  if (!have_header) throw Exit(BadInput, path.string() + ": empty (no header line)");
  return csv;
}

// gnuplot single-quoted string: only the quote itself needs escaping (doubled).
std::string gq(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

std::string safe_name(const std::string& s) {
  std::string out;
  for (char c : s) out += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '.') ? c : '_';
  return out;
}

// One curve: a column expression of one CSV.
struct Curve {
  const Csv* csv;
  std::string x, y;  // gnuplot using-expressions, e.g. "1" or "($5/$6)"
  std::string title;
  std::size_t column = 0;  // the plain column y is (0: an expression)
};
struct Panel {
  std::string xlabel, ylabel;
  bool enhanced_labels = false;  // true for the paper's figures (subscripts, Greek)
  std::vector<Curve> curves;
  std::string style = "lines lw 2";
  // A log axis when every curve is positive and spans more than 4 decades: kinetic energy
  // of a settling packing falls by 10 orders of magnitude, invisible on a linear axis.
  bool log_y() const {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    for (const Curve& c : curves) {
      if (c.column == 0) return false;
      lo = std::min(lo, c.csv->lo[c.column]);
      hi = std::max(hi, c.csv->hi[c.column]);
    }
    return !curves.empty() && lo > 0 && hi > 1e4 * lo;
  }
};
struct Figure {
  std::string name;  // file stem in OUT_DIR
  std::string title;
  std::vector<Panel> panels;  // stacked vertically
};

std::string col(std::size_t i) { return "($" + std::to_string(i + 1) + ")"; }

// `dir` is the folder the script and its PNG are written to: data paths are relative to it.
std::string script_for(const Figure& f, const fs::path& dir) {
  std::ostringstream s;
  s << "# Made by `grains plot`. Remake the figure with:  gnuplot " << f.name << ".gp\n"
    << "# (from any folder: the CSV paths below are relative to this script's folder, which the\n"
    << "# script changes into after opening its output; `gnuplot -e \"outfile='x.png'\" " << f.name
    << ".gp` writes elsewhere, relative to where gnuplot was started)\n"
    << "gp_dir(s) = strlen(s) == 0 ? '' : (s[strlen(s):strlen(s)] eq '/' ? s : gp_dir(s[1:strlen(s) - 1]))\n"
    << "gp_here = exists(\"ARG0\") ? gp_dir(ARG0) : ''\n"
    << "if (!exists(\"outfile\")) outfile = gp_here . " << gq(f.name + ".png") << "\n"
    << "set encoding utf8\n"
    << "set terminal pngcairo size 1000," << (f.panels.size() > 1 ? 900 : 650) << " enhanced font 'sans,11'\n"
    << "set output outfile\n"
    << "if (gp_here ne '') cd gp_here\n"
    << "set datafile separator ','\n"
    << "set datafile commentschars '#'\n"
    << "set grid\n"
    << "set key outside right top noenhanced\n";
  if (f.panels.size() > 1)
    s << "set multiplot layout " << f.panels.size() << ",1 title " << gq(f.title) << " noenhanced\n";
  else
    s << "set title " << gq(f.title) << " noenhanced\n";
  for (const Panel& p : f.panels) {
    const char* enh = p.enhanced_labels ? "" : " noenhanced";
    s << "set xlabel " << gq(p.xlabel) << enh << "\n"
      << "set ylabel " << gq(p.ylabel) << enh << "\n"
      << (p.log_y() ? "set logscale y\nset format y '%.0e'\n" : "unset logscale y\nset format y '% h'\n");
    s << "plot ";
    for (std::size_t i = 0; i < p.curves.size(); ++i) {
      const Curve& c = p.curves[i];
      const fs::path rel = c.csv->path.lexically_relative(dir);
      s << (i ? ", \\\n     " : "") << gq((rel.empty() ? c.csv->path : rel).generic_string()) << " skip " << c.csv->skip << " using " << c.x << ":"
        << c.y << " with " << p.style << " title " << gq(c.title);
    }
    s << "\n";
  }
  if (f.panels.size() > 1) s << "unset multiplot\n";
  s << "set output\n";
  return s.str();
}

std::optional<fs::path> find_gnuplot() {
  if (const char* g = std::getenv("GRAINS_GNUPLOT"); g && *g) {
    if (::access(g, X_OK) == 0) return fs::path(g);
    return std::nullopt;
  }
  const char* path = std::getenv("PATH");
  std::stringstream ss(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(ss, dir, ':')) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / "gnuplot";
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return std::nullopt;
}

// Runs gnuplot on the script with outfile=tmp; returns its stderr on failure.
bool run_gnuplot(const fs::path& gnuplot, const fs::path& script, const fs::path& out, std::string& err) {
  const fs::path errfile = out.string() + ".err";
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, errfile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
  const std::string e = "outfile=" + gq(out.string());
  std::vector<std::string> args = {gnuplot.string(), "-e", e, script.string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid;
  const int rc = posix_spawn(&pid, gnuplot.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) {
    err = std::string("cannot start ") + gnuplot.string() + ": " + std::strerror(rc);
    return false;
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  std::ifstream ef(errfile);
  std::stringstream es;
  es << ef.rdbuf();
  err = es.str();
  std::error_code ec;
  fs::remove(errfile, ec);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(out) && fs::file_size(out) > 0;
}

struct Group {
  const char* name;   // figure suffix
  const char* label;  // y label
  bool (*match)(const std::string& lower_name);
};
bool has(const std::string& s, const char* w) { return s.find(w) != std::string::npos; }
const Group kGroups[] = {
    {"energy", "energy",
     [](const std::string& c) { return has(c, "kinetic") || has(c, "potential") || has(c, "total") || has(c, "energy"); }},
    {"coordination", "coordination number", [](const std::string& c) { return has(c, "coordination"); }},
    {"void_ratio", "void ratio / porosity",
     [](const std::string& c) { return has(c, "void") || has(c, "porosity") || has(c, "fraction"); }},
    {"stress", "stress", [](const std::string& c) { return has(c, "stress") || has(c, "pressure") || has(c, "deviatoric"); }},
    {"walls", "wall position", [](const std::string& c) { return has(c, "wall") && !has(c, "contact"); }},
};

std::string curve_title(const Csv& c, const std::string& what, std::size_t nruns) {
  return nruns > 1 ? c.run + ": " + what : what;
}

// The paper's triaxial figures, one line per run, from the CSV of each run that has the
// columns. Strains are read as fractions and drawn in percent, like the paper.
void triaxial_figures(const std::vector<const Csv*>& tri, std::size_t nruns, std::vector<Figure>& out) {
  if (tri.empty()) return;
  Figure f25{"fig25_stress_ratio_volumetric_strain", "q/p and volumetric strain against axial strain (paper Fig. 25)", {}};
  Figure f26{"fig26_normal_force_coordination", "mean normal force and coordination number against axial strain (paper Fig. 26)", {}};
  Panel qp{"axial strain ε_a (%)", "q/p", true, {}}, ev{"axial strain ε_a (%)", "volumetric strain ε_v (%)", true, {}};
  Panel fn{"axial strain ε_a (%)", "mean normal contact force (N)", true, {}},
      zc{"axial strain ε_a (%)", "coordination number Z", true, {}};
  for (const Csv* c : tri) {
    const std::size_t a = *c->find("axial_strain");
    const std::string x = "(100*" + col(a) + ")";
    const std::string title = nruns > 1 ? c->run : c->path.filename().string();
    if (auto i = c->find("q_over_p"))
      qp.curves.push_back({c, x, col(*i), title});
    else if (auto q = c->find("q"), p = c->find("p"); q && p)
      qp.curves.push_back({c, x, "(" + col(*q) + "/" + col(*p) + ")", title});
    if (auto i = c->find("volumetric_strain")) ev.curves.push_back({c, x, "(100*" + col(*i) + ")", title});
    if (auto i = c->find("mean_normal_force")) fn.curves.push_back({c, x, col(*i), title});
    if (auto i = c->find("coordination_number")) zc.curves.push_back({c, x, col(*i), title});
  }
  for (Panel* p : {&qp, &ev})
    if (!p->curves.empty()) f25.panels.push_back(*p);
  for (Panel* p : {&fn, &zc})
    if (!p->curves.empty()) f26.panels.push_back(*p);
  if (!f25.panels.empty()) out.push_back(f25);
  if (!f26.panels.empty()) out.push_back(f26);
}

// Figures for all CSVs that share a file name across runs (energy.csv of run 1 and run 2).
void series_figures(const std::string& stem, const std::vector<const Csv*>& csvs, std::size_t nruns,
                    const std::vector<std::string>& only, std::vector<Figure>& out) {
  // Columns in the order of the first CSV, then any the others add.
  std::vector<std::string> cols;
  for (const Csv* c : csvs)
    for (std::size_t i = 1; i < c->columns.size(); ++i)
      if (std::find(cols.begin(), cols.end(), c->columns[i]) == cols.end()) cols.push_back(c->columns[i]);
  const std::string xname = csvs.front()->columns.front();
  // A distribution per stage (the engine's coordination.csv: coordination,stage,count,
  // fraction; the paper's Fig. 21D): one histogram per run and stage, not time series.
  const auto is_hist = [](const Csv* c) {
    const std::string x = lower(c->columns.front());
    return c->find("stage") && (c->find("fraction") || c->find("count")) && !has(x, "time") && !has(x, "step");
  };
  if (only.empty() && std::all_of(csvs.begin(), csvs.end(), is_hist)) {
    Figure f{safe_name(stem) + "_histogram", stem + ": distribution per stage", {{xname, "", false, {}}}};
    for (const Csv* c : csvs) {
      const bool frac = c->find("fraction").has_value();
      const std::size_t y = frac ? *c->find("fraction") : *c->find("count");
      const std::size_t st = *c->find("stage");
      f.panels[0].ylabel = frac ? "fraction" : "count";
      for (double s : c->stages) {
        char v[32];
        std::snprintf(v, sizeof v, "%g", s);
        const std::string pick = "(" + col(st) + "==" + v + " ? " + col(y) + " : 1/0)";
        f.panels[0].curves.push_back({c, "1", pick, (nruns > 1 ? c->run + ": " : std::string()) + "stage " + v});
      }
    }
    if (f.panels[0].curves.size() == 1) f.panels[0].style = "boxes fill solid 0.5 border";
    else f.panels[0].style = "linespoints lw 2 pt 7";
    if (!f.panels[0].curves.empty()) out.push_back(f);
    return;
  }
  auto curves_of = [&](const std::string& name) {
    std::vector<Curve> v;
    for (const Csv* c : csvs)
      if (auto i = c->find(name); i && *i != 0 && c->finite[*i])
        v.push_back({c, "1", col(*i), curve_title(*c, name, nruns), *i});
    return v;
  };
  if (!only.empty()) {
    Figure f{safe_name(stem) + "_selected", stem, {{xname, "", false, {}}}};
    for (const auto& name : only) {
      auto v = curves_of(name);
      f.panels[0].curves.insert(f.panels[0].curves.end(), v.begin(), v.end());
    }
    if (!f.panels[0].curves.empty()) out.push_back(f);
    return;
  }
  std::set<std::string> grouped;
  for (const Group& g : kGroups) {
    Figure f{safe_name(stem) + "_" + g.name, stem + ": " + g.label, {{xname, g.label, false, {}}}};
    for (const auto& name : cols) {
      if (grouped.count(name) || !g.match(lower(name))) continue;
      auto v = curves_of(name);
      if (v.empty()) continue;
      grouped.insert(name);
      f.panels[0].curves.insert(f.panels[0].curves.end(), v.begin(), v.end());
    }
    if (!f.panels[0].curves.empty()) out.push_back(f);
  }
  for (const auto& name : cols) {
    // counters against time are not worth a figure each
    if (grouped.count(name) || name == "step" || name == "stage") continue;
    Figure f{safe_name(stem) + "_" + safe_name(name), stem + ": " + name, {{xname, name, false, {}}}};
    f.panels[0].curves = curves_of(name);
    if (!f.panels[0].curves.empty()) out.push_back(f);
  }
}

void run_plot(const std::vector<std::string>& runs, std::string out_dir, const std::vector<std::string>& only) {
  if (runs.empty()) throw Exit(BadInput, "no run folder given");
  std::vector<std::vector<Csv>> all;
  // Legend names: each run's folder name (or a CSV's stem). Runs that share one (a/spheres,
  // b/spheres: the same scene run twice) are told apart by their parent folder's name
  // ("a/spheres", "b/spheres"); only if that too is shared does a number follow (#2, ...).
  std::vector<std::string> leaf(runs.size()), parent(runs.size());
  std::map<std::string, int> uses;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const fs::path p(runs[i]);
    fs::path norm = fs::absolute(p).lexically_normal();
    if (norm.filename().empty()) norm = norm.parent_path();
    const bool csv_file = !fs::is_directory(p) && p.extension() == ".csv";
    leaf[i] = csv_file ? p.stem().string() : norm.filename().string();
    parent[i] = norm.parent_path().filename().string();
    ++uses[leaf[i]];
  }
  std::set<std::string> names;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const std::string& r = runs[i];
    const fs::path p(r);
    if (!fs::exists(p)) throw Exit(BadInput, r + ": no such run folder");
    std::vector<fs::path> files;
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file() && e.path().extension() == ".csv") files.push_back(e.path());
    } else if (p.extension() == ".csv") {
      files.push_back(p);
    } else {
      throw Exit(BadInput, r + ": not a run folder or a .csv file");
    }
    if (files.empty()) throw Exit(BadInput, r + ": no .csv time series in this folder");
    std::sort(files.begin(), files.end());
    const std::string name = uses[leaf[i]] > 1 && !parent[i].empty() ? parent[i] + "/" + leaf[i] : leaf[i];
    std::string unique = name;
    for (int k = 2; names.count(unique); ++k) unique = name + "#" + std::to_string(k);
    names.insert(unique);
    std::vector<Csv> csvs;
    for (const auto& f : files) csvs.push_back(read_csv(f, unique));
    all.push_back(std::move(csvs));
  }
  if (out_dir.empty()) {
    if (runs.size() > 1) throw Exit(BadInput, "several runs: give the output folder with -o OUT_DIR");
    out_dir = (fs::is_directory(runs[0]) ? fs::path(runs[0]) : fs::path(runs[0]).parent_path()) / "plots";
  }
  const auto gnuplot = find_gnuplot();
  if (!gnuplot)
    throw Exit(Failure, "gnuplot not found (PATH or $GRAINS_GNUPLOT): install it, e.g. apt-get install gnuplot-nox");

  std::vector<Figure> figures;
  std::map<std::string, std::vector<const Csv*>> by_stem;
  std::vector<const Csv*> triaxial;
  for (const auto& run : all) {
    bool tri_found = false;
    for (const auto& c : run) {
      if (c.rows == 0) {
        std::cerr << "grains plot: " << c.path.string() << ": no data rows yet, skipped\n";
        continue;
      }
      by_stem[c.path.stem().string()].push_back(&c);
      if (!tri_found && c.find("axial_strain") &&
          (c.find("q_over_p") || (c.find("q") && c.find("p")) || c.find("volumetric_strain") ||
           c.find("mean_normal_force") || c.find("coordination_number"))) {
        triaxial.push_back(&c);
        tri_found = true;
      }
    }
  }
  if (by_stem.empty()) throw Exit(BadInput, "no CSV file has data rows");
  if (only.empty()) triaxial_figures(triaxial, runs.size(), figures);
  for (const auto& [stem, csvs] : by_stem) series_figures(stem, csvs, runs.size(), only, figures);
  if (figures.empty()) throw Exit(BadInput, "nothing to plot (no column with finite values matched)");

  const fs::path out(out_dir);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw Exit(Failure, out.string() + ": cannot create: " + ec.message());
  out_dir = fs::absolute(out).lexically_normal().string();
  // Every figure is drawn into temporaries first and renamed into place only when all of
  // them succeeded: a failed gnuplot leaves the previous plots of the folder as they were.
  std::vector<AtomicFile> done;
  std::vector<fs::path> pngs;
  for (const Figure& f : figures) {
    const fs::path png = fs::path(out_dir) / (f.name + ".png");
    const fs::path gp = fs::path(out_dir) / (f.name + ".gp");
    AtomicFile gp_file(gp.string()), png_file(png.string());
    gp_file.write([&](std::ostream& s) { s << script_for(f, fs::path(out_dir)); });
    std::string err;
    if (!run_gnuplot(*gnuplot, gp_file.temp(), png_file.temp(), err))
      throw Exit(Failure, "gnuplot failed on " + gp.string() + ": " + trim(err));
    done.push_back(std::move(gp_file));
    done.push_back(std::move(png_file));
    pngs.push_back(png);
  }
  for (AtomicFile& f : done) f.commit();
  for (const fs::path& png : pngs) std::cout << png.string() << "\n";
}

void setup(CLI::App& app) {
  struct Opts {
    std::vector<std::string> runs, columns;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  app.add_option("runs", o->runs, "run folders (or .csv files); several go on the same figures")->required();
  app.add_option("-o,--out", o->out, "output folder (default RUN_DIR/plots for one run)");
  app.add_option("-c,--column", o->columns, "plot only these columns against the first, on one figure per CSV");
  app.footer(
      "Reads every *.csv in each run folder: a header line of column names, then numeric rows\n"
      "('#' lines are comments). Draws energies, coordination, void ratio, stresses and wall\n"
      "columns as groups and every other column against the first; with axial_strain and\n"
      "q_over_p (or q and p), volumetric_strain, mean_normal_force, coordination_number also the\n"
      "paper's Fig. 25 and Fig. 26. Writes NAME.png and NAME.gp (remake: gnuplot NAME.gp).");
  app.callback([o] { run_plot(o->runs, o->out, o->columns); });
}

const Registrar reg("plot", "PNG plots (gnuplot) of the CSV time series of one or more runs", &setup);

}  // namespace
}  // namespace grains::cli
