// unidiff_bench: the speed and quality benchmarks, one subcommand each.
#include <iostream>

#include <CLI/CLI.hpp>

#include "unidiff/app/cli_program.hpp"
#include "unidiff/bench/grounding_benchmark.hpp"
#include "unidiff/bench/ik_benchmark.hpp"

int main(int argc, char** argv) {
  CLI::App app{"UniDiffGrasp benchmarks: speed and quality figures printed beside the paper's", "unidiff_bench"};
  app.require_subcommand(1);

  int ik_n = 1000;
  std::uint64_t ik_seed = 1;
  auto* ik = app.add_subcommand("ik", "inverse kinematics: success rate, median and p95 solve time, table-top reachability");
  ik->add_option("--poses", ik_n, "random reachable poses per arm")->capture_default_str()->check(CLI::PositiveNumber);
  ik->add_option("--seed", ik_seed, "random seed")->capture_default_str();

  std::string task = "demo/mug/task.json";
  int runs = 20;
  auto* grounding = app.add_subcommand("grounding", "grounding time per stage on a 1280x720 organized cloud");
  grounding->add_option("--task", task, "task.json of the scene to ground")->capture_default_str();
  grounding->add_option("--runs", runs, "repetitions")->capture_default_str()->check(CLI::PositiveNumber);

  return unidiff::runCliProgram("unidiff_bench", app, argc, argv, [&] {
    if (ik->parsed()) return unidiff::runIkBenchmark(ik_n, ik_seed, std::cout);
    return unidiff::runGroundingBenchmark(task, runs, std::cout);
  });
}
