#pragma once
// The joint-space path an arm follows to a grasp, as the simulator executes
// it: neutral -> via pose (the pre-grasp raised along base z, when IK reaches
// it) -> pre-grasp -> grasp, each leg a straight line in joint space. The
// planner checks the arm's links along it (ArmCollider) and writes the via
// joints into the result, so that what is checked is what is executed.
#include <functional>
#include <optional>

#include "unidiff/common/transform.hpp"
#include "unidiff/robot/inverse_kinematics.hpp"
#include "unidiff/robot/kinematics.hpp"

namespace unidiff {

struct ApproachConfig {
  double via_height = 0.15;       ///< m above the pre-grasp (0: no via pose)
  double max_joint_move = 1.2;    ///< rad; a via pose farther than this from the pre-grasp (any joint) is not used
  double sample_step = 0.05;      ///< rad; path samples are at most this far apart in every joint
};

struct ApproachPath {
  ArmJoints start = ArmJoints::Zero();  ///< the arm's neutral pose
  std::optional<ArmJoints> via;
  ArmJoints pregrasp = ArmJoints::Zero(), grasp = ArmJoints::Zero();
};

/// The via pose for a pre-grasp at `T_base_pregrasp` reached with
/// `q_pregrasp`: IK of the pose raised by cfg.via_height, the one attempt
/// seeded at the pre-grasp (so it stays on its branch); nullopt when that
/// does not solve or moves a joint more than cfg.max_joint_move.
std::optional<ArmJoints> solveVia(const RobotModel& robot, KinematicsWorkspace& ws, Arm arm,
                                  const Isometry3& T_base_pregrasp, const ArmJoints& q_pregrasp,
                                  const ApproachConfig& cfg, const IkConfig& ik);

/// The legs of an ApproachPath, in the order they are moved.
enum class PathLeg { ToVia, ToPregrasp, Approach };
const char* toString(PathLeg leg);  ///< "to the via pose", "to the pre-grasp", "approach"

/// Calls `visit(q, leg)` for configurations along the path, the legs' ends
/// included and at most cfg.sample_step apart in every joint. Stops early,
/// returning false, when `visit` returns false; true otherwise.
bool walkPath(const ApproachPath& path, const ApproachConfig& cfg,
              const std::function<bool(const ArmJoints&, PathLeg leg)>& visit);

}  // namespace unidiff
