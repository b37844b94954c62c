// unidiff_bench: the speed and quality benchmarks, one subcommand each.
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>

#include "unidiff/bench/grounding_benchmark.hpp"
#include "unidiff/bench/ik_benchmark.hpp"
#include "unidiff/common/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"UniDiffGrasp benchmarks: speed and quality figures printed beside the paper's", "unidiff_bench"};
  app.require_subcommand(1);

  int ik_n = 1000;
  std::uint64_t ik_seed = 1;
  auto* ik = app.add_subcommand("ik", "inverse kinematics: success rate, median and p95 solve time, table-top reachability");
  ik->add_option("--poses", ik_n, "random reachable poses per arm")->capture_default_str();
  ik->add_option("--seed", ik_seed, "random seed")->capture_default_str();

  std::string task = "demo/mug/task.json";
  int runs = 20;
  auto* grounding = app.add_subcommand("grounding", "grounding time per stage on a 1280x720 organized cloud");
  grounding->add_option("--task", task, "task.json of the scene to ground")->capture_default_str();
  grounding->add_option("--runs", runs, "repetitions")->capture_default_str()->check(CLI::PositiveNumber);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "unidiff_bench: error: %s (see --help)\n", e.what());
    return e.get_exit_code() != 0 ? e.get_exit_code() : 2;
  }
  try {
    if (ik->parsed()) return unidiff::runIkBenchmark(ik_n, ik_seed, std::cout);
    if (grounding->parsed()) return unidiff::runGroundingBenchmark(task, runs, std::cout);
  } catch (const unidiff::InputError& e) {
    std::fprintf(stderr, "unidiff_bench: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unidiff_bench: internal error: %s\n", e.what());
    return 1;
  }
  return 0;
}
