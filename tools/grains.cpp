// grains: fit, describe, build libraries of, and simulate real non-spherical grains.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>
#include <string>

#include "commands.h"
#include "grains/dem/comm.h"
#include "grains/shape/output_file.h"
#include "grains/shape/poly_superellipsoid.h"
#include "grains/shape/validate.h"

namespace grains::cli {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace grains::cli

namespace {

// Every process of an mpirun ends through here: MPI_Finalize after a command that ended the
// same way on every rank, MPI_Abort after a failure (the other ranks may be waiting for this
// one in a collective: MPI_Finalize would wait with them for ever).
struct ParallelGuard {
  int code = grains::cli::Ok;
  bool consistent = true;  // every rank ends with `code` (no failure on this rank alone)
  int done(int c, bool same_everywhere = false) {
    code = c;
    consistent = c == grains::cli::Ok || same_everywhere;
    return c;
  }
  ~ParallelGuard() {
    if (!consistent) grains::dem::abort_parallel(code);
    grains::dem::finalize_parallel();
  }
};

// The subcommand argv names: the first argument that is not an option (the top level has
// only flags: --help, --version). Empty when there is none.
std::string subcommand_of(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (argv[i][0] != '-') return argv[i];
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  // OpenMP threads that spin while they wait make two threads many times slower than one on
  // a host busy with other work (measured in bench/dem.md); passive waiting
  // costs little when idle. libgomp reads the policy once, before main, so unless the user
  // chose one (OMP_WAIT_POLICY or GOMP_SPINCOUNT) grains starts itself again with it set.
  if (!std::getenv("OMP_WAIT_POLICY") && !std::getenv("GOMP_SPINCOUNT")) {
    setenv("OMP_WAIT_POLICY", "passive", 1);
    execv("/proc/self/exe", argv);  // returns only on failure: go on with the default policy
  }
  using namespace grains::cli;
  // After the re-exec (the same process, its environment kept: mpirun's variables too), so
  // MPI starts once. A plain start calls no MPI; see docs/mpi.md.
  if (int rc = grains::dem::init_parallel(&argc, &argv)) return rc;
  ParallelGuard parallel;
  CLI::App app{"grains: poly-superellipsoid grains from scans to DEM"};
  app.set_version_flag("--version", std::string("grains ") + GRAINS_VERSION);
  app.require_subcommand(1);
  auto& cmds = registry();
  // Only `grains run` shares its work over ranks; every other command is a serial tool that
  // N ranks would run N times over the same outputs. All ranks refuse alike, rank 0 says why.
  grains::dem::Comm& comm = grains::dem::process_comm();
  if (comm.size() > 1) {
    std::string sub = subcommand_of(argc, argv);
    bool known = std::any_of(cmds.begin(), cmds.end(), [&](const Command& c) { return c.name == sub; });
    if (known && sub != "run") {
      if (comm.rank() == 0)
        std::cerr << "grains " << sub << ": a serial command, started as one of " << comm.size()
                  << " MPI ranks: run it without mpirun (only `grains run` uses several ranks)\n";
      return parallel.done(BadInput, true);
    }
  }
  std::sort(cmds.begin(), cmds.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
  std::string current;
  for (auto& c : cmds) {
    CLI::App* sub = app.add_subcommand(c.name, c.help);
    c.setup(*sub);
    sub->parse_complete_callback([&current, name = c.name] { current = name; });
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 uses its own codes; help/version are success (CLI11 prints them), bad options
    // are bad input (2) reported as ONE stderr line naming the option and value (CLI11's own
    // report adds a second "Run with --help" line).
    if (e.get_exit_code() == 0) return parallel.done(app.exit(e) == 0 ? Ok : BadInput, true);
    std::cerr << "grains" << (current.empty() ? "" : " " + current) << ": " << e.what() << "\n";
    return parallel.done(BadInput, true);
  } catch (const Exit& e) {
    if (!e.everywhere || grains::dem::process_comm().rank() == 0) std::cerr << "grains " << current << ": " << e.what() << "\n";
    return parallel.done(e.code, e.everywhere);
  } catch (const grains::ShapeError& e) {
    std::cerr << "grains " << current << ": " << e.what() << "\n";
    return parallel.done(BadInput);
  } catch (const grains::InputError& e) {
    std::cerr << "grains " << current << ": " << e.what() << "\n";
    return parallel.done(BadInput);
  } catch (const grains::OutputError& e) {
    std::cerr << "grains " << current << ": " << e.what() << "\n";
    return parallel.done(Failure);
  } catch (const std::exception& e) {
    std::cerr << "grains " << current << ": error: " << e.what() << "\n";
    return parallel.done(Failure);
  }
  return parallel.done(Ok);
}
