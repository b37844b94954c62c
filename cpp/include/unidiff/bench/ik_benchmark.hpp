#pragma once
// The IK benchmark (`unidiff_bench ik`): success rate and solve times of
// solveIk on random reachable poses, and reachability of a table-top grid of
// top-down grasps, for both arms.
#include <cstdint>
#include <ostream>

namespace unidiff {

/// Solves IK (default IkConfig, restarts seeded from `seed`) for `n` random
/// reachable poses per arm (FK of joints drawn uniformly within the limits,
/// solved from the neutral pose), then for a grid of top-down grasps over the
/// table (x 0.50..0.85, y -0.35..0.35, z -0.15..0.05 in base, 0.05 m steps,
/// gripper yaw 0/90/180/270 deg), and prints success rates, median and p95
/// solve times (ms) and a reachability map to `out`. Returns 0 (the process
/// exit code). Throws std::invalid_argument when n < 1.
int runIkBenchmark(int n, std::uint64_t seed, std::ostream& out);

}  // namespace unidiff
