// Runs the built `grains` binary as a user would: exit code, stdout and stderr apart.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace grains::test {

struct CliResult {
  int code = -1;  // exit status; -1 when killed by a signal (a crash)
  std::string out, err;
};

inline const std::string& grains_binary() {
  static const std::string bin = std::string(GRAINS_BINARY_DIR) + "/bin/grains";
  return bin;
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `args` is passed to the shell after the binary's path.
inline CliResult run_grains(const std::string& args) {
  static int calls = 0;
  const auto err = std::filesystem::temp_directory_path() /
                   ("grains_cli_err_" + std::to_string(::getpid()) + "_" + std::to_string(calls++));
  const std::string cmd = grains_binary() + " " + args + " 2>" + err.string();
  CliResult r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  std::size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.err = read_file(err);
  std::filesystem::remove(err);
  return r;
}

}  // namespace grains::test
