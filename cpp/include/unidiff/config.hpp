#pragma once
// The one typed config of the planner: every tunable a user may set, with its
// default, grouped by pipeline stage, and exposed as --<stage>.<name> flags.
#include <string>

#include <CLI/CLI.hpp>

#include "unidiff/collision/collision_config.hpp"
#include "unidiff/collision/occlusion_shadow.hpp"
#include "unidiff/diffusion/langevin.hpp"
#include "unidiff/grounding/grounding_config.hpp"
#include "unidiff/selection/dual_arm.hpp"
#include "unidiff/selection/part_hit.hpp"
#include "unidiff/selection/single_arm.hpp"

namespace unidiff {

/// How grasps are generated (the paper's Table 1 rows).
enum class GraspMethod {
  Object,      ///< unconstrained on P, best energy (GroundedSAM + GraspNet-like)
  Filter,      ///< unconstrained on P, keep samples on Pt, best energy (ThinkGrasp-like)
  PartGuided,  ///< part-guided diffusion (ours; single and dual arm)
  RandomRegions,  ///< dual arm: two random FPS+KNN regions on P, the lowest-energy pair (the paper's Table 2 baseline)
};
const char* toString(GraspMethod m);
/// "object" | "filter" | "part-guided" | "random-regions"; throws InputError("--method") otherwise.
GraspMethod parseGraspMethod(const std::string& text);

struct PlannerConfig {
  GroundingConfig grounding;
  LangevinConfig diffusion;
  /// Scene checks: each point 1 mm fat, 2 noisy points tolerated; grippers of a pair 1 cm apart.
  CollisionConfig collision{0.001, 2, 0.01};
  ShadowConfig shadow;  ///< the unseen side behind P, occupied for the gripper check
  SelectionConfig selection;
  DualArmConfig dual;
  StabilityConfig stability;  ///< force closure of the pads on the observed surface (both modes)
  PartHitConfig part_hit;
  GraspMethod method = GraspMethod::PartGuided;
};

/// Adds one flag per tunable to `app` (shown with its default by --help).
void addConfigOptions(CLI::App& app, PlannerConfig& cfg);

}  // namespace unidiff
