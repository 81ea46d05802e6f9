// grains: fit, describe, build libraries of, and simulate real non-spherical grains.
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <iostream>

#include "commands.h"
#include "grains/shape/output_file.h"
#include "grains/shape/poly_superellipsoid.h"
#include "grains/shape/validate.h"

namespace grains::cli {
std::vector<Command>& registry() {
  static std::vector<Command> commands;
  return commands;
}
}  // namespace grains::cli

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
  CLI::App app{"grains: poly-superellipsoid grains from scans to DEM"};
  app.set_version_flag("--version", std::string("grains ") + GRAINS_VERSION);
  app.require_subcommand(1);
  auto& cmds = registry();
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
    if (e.get_exit_code() == 0) return app.exit(e) == 0 ? Ok : BadInput;
    std::cerr << "grains" << (current.empty() ? "" : " " + current) << ": " << e.what() << "\n";
    return BadInput;
  } catch (const Exit& e) {
    std::cerr << "grains " << current << ": " << e.what() << "\n";
    return e.code;
  } catch (const grains::ShapeError& e) {
    std::cerr << "grains " << current << ": " << e.what() << "\n";
    return BadInput;
  } catch (const grains::InputError& e) {
    std::cerr << "grains " << current << ": " << e.what() << "\n";
    return BadInput;
  } catch (const grains::OutputError& e) {
    std::cerr << "grains " << current << ": " << e.what() << "\n";
    return Failure;
  } catch (const std::exception& e) {
    std::cerr << "grains " << current << ": error: " << e.what() << "\n";
    return Failure;
  }
  return Ok;
}
