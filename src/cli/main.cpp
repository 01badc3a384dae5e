// The wheatdem program: subcommands run, bench (and, later, plant, lab, ...). Library code
// never exits; this file turns errors into messages and exit codes (2 = bad input).
#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <cstdio>
#include <exception>

#include "app/bench.hpp"

int main(int argc, char** argv) {
  CLI::App app{"wheatdem: DEM simulation of wheat plants and the machines that harvest them"};
  app.require_subcommand(0, 1);

  wheatdem::app::BenchOptions bench;
  CLI::App* bench_cmd = app.add_subcommand("bench", "time a benchmark problem; last line sphere_steps_per_s=<n>");
  bench_cmd->add_option("problem", bench.problem, "settle")->required();
  bench_cmd->add_option("--threads", bench.threads, "OpenMP threads (0: default)");
  bench_cmd->add_option("--from", bench.from_file, "start state, one 'x y z radius' (m) per line");
  bench_cmd->add_option("--steps", bench.timed_steps, "timed steps");
  bench_cmd->add_option("--warm", bench.warm_steps, "untimed steps before timing");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*bench_cmd) {
      wheatdem::app::run_bench(bench);
      return 0;
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "wheatdem: error: {}\n", e.what());
    return 2;
  }
  return 0;
}
