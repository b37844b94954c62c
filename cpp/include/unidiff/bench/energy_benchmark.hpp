#pragma once
// The energy benchmarks behind `unidiff_bench energy` and `unidiff_bench sample`.
#include <cstdint>
#include <filesystem>
#include <ostream>

#include "unidiff/diffusion/langevin.hpp"

namespace unidiff {

struct EnergyBenchmarkOptions {
  std::filesystem::path weights;  ///< empty: the shipped weights
  std::filesystem::path cloud;    ///< .npy (N x 3, normalised units)
  std::filesystem::path poses;    ///< .npy (B x 4 x 4, normalised units)
  float k = 0.0f;
  int threads = 2;
  int repeats = 20;
};

/// Times energy + pose gradient of the C++ runtime on the given batch and
/// this machine's fp32 matrix-multiply rate (Eigen, same threads), and
/// prints one JSON object: poses_per_s, gflops (achieved), gemm_gflops, flops_per_pose.
int runEnergyBenchmark(const EnergyBenchmarkOptions& o, std::ostream& out);

struct SampleToolOptions {
  std::filesystem::path weights;  ///< empty: the shipped weights
  std::filesystem::path cloud;    ///< object cloud P (.npy, N x 3, metres)
  std::filesystem::path part;     ///< optional part cloud Pt (.npy, metres): part-guided
  std::filesystem::path out;      ///< grasps (.npy, N x 4 x 4, metres, the clouds' frame)
  LangevinConfig langevin;
  std::uint64_t seed = 0;
  bool collision_guard = false;  ///< follow the collision barrier on P too (langevin.collision), as the planner does
};

/// Langevin sampling on clouds from files; writes the poses and, beside
/// them (<out>.energy.npy), E(H, 0, P) per pose. Prints a one-line summary.
int runSampleTool(const SampleToolOptions& o, std::ostream& out);

}  // namespace unidiff
