#pragma once
// Candidate grasps around a known object, for labelling.
#include <random>
#include <vector>

#include "unidiff/common/transform.hpp"
#include "unidiff/robot/gripper.hpp"
#include "unidiff/selection/surface_points.hpp"

namespace unidiff {

enum class GraspKind { Antipodal = 0, NearSurface = 1, HardNegative = 2, Given = 3 };

struct SampledGrasp {
  Isometry3 T_object_grasp;
  GraspKind kind;
};

struct SamplerConfig {
  double depth_jitter_back = 0.015;   ///< m; contacts may sit this far towards the palm from the pad centre
  double depth_jitter_front = 0.012;  ///< m; ... or this far towards the fingertips (beyond: off the pads)
  int approaches_per_pair = 4;        ///< approach directions tried about each antipodal pair's axis
  double near_surface_sigma = 0.02;   ///< m; offset of near-surface grasp centres from a surface point
  double perturb_translation = 0.004; ///< m; std-dev of hard-negative perturbations
  double perturb_rotation = 0.08;     ///< rad; std-dev of hard-negative perturbations
};

/// Antipodal sampling: a surface point (parts drawn uniformly, then a point of
/// the part), the first opposite surface point along its inward normal within
/// the gripper's range, the closing axis through both, several approaches
/// about that axis, and a random depth each.
std::vector<SampledGrasp> sampleAntipodal(const GripperModel& gripper, const SurfacePoints& surface, int n,
                                          const SamplerConfig& cfg, std::mt19937_64& rng);

/// Random orientations with the grasp centre near a random surface point.
std::vector<SampledGrasp> sampleNearSurface(const GripperModel& gripper, const SurfacePoints& surface, int n,
                                            const SamplerConfig& cfg, std::mt19937_64& rng);

/// Small random perturbations of `seeds` (typically positives): hard negatives and near-misses.
std::vector<SampledGrasp> perturb(const std::vector<Isometry3>& seeds, int n, const SamplerConfig& cfg,
                                  std::mt19937_64& rng);

/// A uniformly random rotation.
Eigen::Matrix3d randomRotation(std::mt19937_64& rng);

}  // namespace unidiff
