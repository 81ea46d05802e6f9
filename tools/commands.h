// Subcommand registry. Each tools/cmd_*.cpp defines one subcommand and registers it with
//   static const grains::cli::Registrar reg("name", "one-line help", &setup);
// where setup(CLI::App& sub) adds options and sets sub.callback(...). Keeping the
// registry here means adding a subcommand never edits a shared file.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace grains::cli {

// Exit codes shared by every subcommand.
// Unstable: `grains run` stopped by its stability guard (the time step is too large).
enum ExitCode : int { Ok = 0, Failure = 1, BadInput = 2, PartialFailure = 3, Unstable = 4 };

// Throw from a subcommand callback to exit with `code` after printing `what()` as one line
// on stderr, prefixed with "grains <subcommand>: ".
struct Exit : std::runtime_error {
  int code;
  // Every rank of an mpirun ends so, at the same point (a scene error, an interrupted or
  // unstable run): rank 0 says why and all end cleanly, instead of one rank's failure.
  bool everywhere = false;
  Exit(int c, const std::string& msg, bool all_ranks = false) : std::runtime_error(msg), code(c), everywhere(all_ranks) {}
};

using Setup = std::function<void(CLI::App&)>;
struct Command {
  std::string name, help;
  Setup setup;
};
std::vector<Command>& registry();

struct Registrar {
  Registrar(std::string name, std::string help, Setup setup) {
    registry().push_back({std::move(name), std::move(help), std::move(setup)});
  }
};

}  // namespace grains::cli
