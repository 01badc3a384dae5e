// Running the wheatdem binary from a test, and reading the files it writes: shared by the
// CLI tests of every suite (test_cli, test_plant_cli, test_lab_calibrate, test_generators,
// test_machines_scenario).
#pragma once

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace wheatdem::testing_support {

struct CliRun {
  int exit_code;
  std::string output;  // stdout and stderr
};

// Runs `wheatdem ARGS` in `cwd`; `env` is prefixed to the command ("OMP_NUM_THREADS=1").
inline CliRun run_wheatdem(const std::string& args, const std::filesystem::path& cwd, const std::string& env = "") {
  const std::string cmd = "cd '" + cwd.string() + "' && " + env + (env.empty() ? "" : " ") + "'" WHEATDEM_BINARY "' " +
                          args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

// A file's bytes as they are.
inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void spit(const std::filesystem::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary) << bytes;
}

}  // namespace wheatdem::testing_support
