// unidiff_bench: the speed and quality benchmarks, one subcommand each.
#include <iostream>

#include <CLI/CLI.hpp>

#include "unidiff/app/cli_program.hpp"
#include "unidiff/bench/energy_benchmark.hpp"
#include "unidiff/bench/grounding_benchmark.hpp"
#include "unidiff/bench/ik_benchmark.hpp"
#include "unidiff/bench/table_benchmark.hpp"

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

  unidiff::EnergyBenchmarkOptions eb;
  auto* energy = app.add_subcommand("energy", "energy + pose gradient throughput of the C++ runtime (JSON line); "
                                              "python -m energy_export.bench runs it beside torch");
  energy->add_option("--weights", eb.weights, "weights file (default: models/energy/energy.bin)");
  energy->add_option("--cloud", eb.cloud, "cloud .npy (N x 3, normalised units)")->required();
  energy->add_option("--poses", eb.poses, "poses .npy (B x 4 x 4, normalised units)")->required();
  energy->add_option("--k", eb.k, "noise level")->capture_default_str();
  energy->add_option("--threads", eb.threads, "threads")->capture_default_str()->check(CLI::PositiveNumber);
  energy->add_option("--repeats", eb.repeats, "timed repetitions")->capture_default_str()->check(CLI::PositiveNumber);

  unidiff::SampleToolOptions so;
  auto* sample = app.add_subcommand("sample", "Langevin grasp sampling on clouds from .npy files (quality evaluation)");
  sample->add_option("--weights", so.weights, "weights file (default: models/energy/energy.bin)");
  sample->add_option("--cloud", so.cloud, "object cloud P .npy (N x 3, metres)")->required();
  sample->add_option("--part", so.part, "part cloud Pt .npy (metres): part-guided sampling");
  sample->add_option("--out", so.out, "grasps .npy (N x 4 x 4, metres)")->required();
  sample->add_option("--samples", so.langevin.samples, "samples")->capture_default_str()->check(CLI::PositiveNumber);
  sample->add_option("--annealed-steps", so.langevin.annealed_steps, "annealed steps")->capture_default_str();
  sample->add_option("--refine-steps", so.langevin.refine_steps, "noise-free steps")->capture_default_str();
  sample->add_option("--k-start", so.langevin.k_start, "noise level of the first annealed step")->capture_default_str();
  sample->add_option("--step", so.langevin.step, "annealed step size factor")->capture_default_str();
  sample->add_option("--noise", so.langevin.noise, "injected noise scale")->capture_default_str();
  sample->add_option("--refine-step", so.langevin.refine_step, "refinement step size factor")->capture_default_str();
  sample->add_option("--seed", so.seed, "seed")->capture_default_str();
  sample->add_flag("--collision-guard", so.collision_guard,
                   "also follow the barrier that keeps the gripper boxes off P's points (as the planner does)");

  // The table benchmarks take the Python benchmark's own flags (see their --help).
  std::vector<std::string> table_args;
  auto* table1 = app.add_subcommand("table1", "the paper's Table 1 analogue: 7 single-arm categories x 3 methods, "
                                              "executed in unidiff_sim (python -m unidiffgrasp.bench.single_arm)");
  auto* table2 = app.add_subcommand("table2", "the paper's Table 2 analogue: 4 dual-arm categories x 2 methods, "
                                              "executed in unidiff_sim (python -m unidiffgrasp.bench.dual_arm)");
  for (auto* t : {table1, table2}) {
    t->allow_extras();
    t->prefix_command();
    t->set_help_flag();  // --help goes to the Python benchmark
  }

  return unidiff::runCliProgram("unidiff_bench", app, argc, argv, [&] {
    if (table1->parsed() || table2->parsed()) {
      return unidiff::runTableBenchmark(table1->parsed() ? 1 : 2, (table1->parsed() ? table1 : table2)->remaining(), argv[0]);
    }
    if (ik->parsed()) return unidiff::runIkBenchmark(ik_n, ik_seed, std::cout);
    if (energy->parsed()) return unidiff::runEnergyBenchmark(eb, std::cout);
    if (sample->parsed()) return unidiff::runSampleTool(so, std::cout);
    return unidiff::runGroundingBenchmark(task, runs, std::cout);
  });
}
