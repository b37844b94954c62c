#pragma once
// The two target regions of a dual-arm task. The left region (larger base y,
// the robot's left) goes to the left arm.
#include <cstdint>
#include <string>
#include <vector>

#include "unidiff/io/scene_cloud.hpp"

namespace unidiff {

enum class RegionSplit { Semantic, Geometric, RandomFpsKnn };
const char* toString(RegionSplit s);

struct Regions {
  Cloud left;   ///< base frame
  Cloud right;  ///< base frame
  RegionSplit split = RegionSplit::Semantic;
};

/// Two named regions (two part masks, or two components of one); ordered by mean base y.
Regions semanticRegions(const Cloud& a, const Cloud& b);

/// Two halves of `cloud` split at the median along its principal horizontal
/// (base xy) axis; the half with the larger mean y is the left one.
/// Requires at least two points.
Regions geometricSplit(const Cloud& cloud);

/// Farthest point sampling: `n` indices, starting at `first`.
std::vector<int> farthestPointSample(const Cloud& cloud, int n, int first);

/// The paper's dual-arm baseline: FPS picks `candidates` spread-out centres on
/// P, two of them are drawn at random (seeded), and each region is the
/// `region_points` nearest neighbours of its centre (PCL kd-tree).
Regions randomFpsKnnRegions(const Cloud& object, int region_points, std::uint64_t seed, int candidates = 16);

}  // namespace unidiff
