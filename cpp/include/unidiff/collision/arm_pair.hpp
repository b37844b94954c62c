#pragma once
// The two arms against each other (dual arm) while they move together, as
// the simulator moves them: each phase (neutral -> via -> pre-grasp ->
// grasp) takes both arms from their start to their end on one time scaling,
// so both are checked at the same fraction of the phase, every link capsule
// of one arm (ArmCollider's, margin included) against every capsule of the
// other with FCL's capsule distance. The gripper pair check covers the two
// grippers at the grasp; this covers forearms and wrists on the way, which
// cross in front of the torso when both arms reach for the near side of a
// wide object.
#include <optional>
#include <string>

#include "unidiff/collision/arm_collider.hpp"

namespace unidiff {

/// One arm's joint path as executed, leg by leg: start -> via -> pre-grasp -> grasp
/// (a missing via pose is the pre-grasp, as in the result file).
struct ArmMotion {
  Arm arm = Arm::Left;
  ArmJoints start = ArmJoints::Zero(), via = ArmJoints::Zero(), pregrasp = ArmJoints::Zero(), grasp = ArmJoints::Zero();
};

/// "<link> against <link>" for the first pair of capsules, one of each arm,
/// that touch at some sample of the shared motion (samples at most
/// `sample_step` rad apart in every joint of either arm); nullopt when the
/// arms stay apart, or the collider is disabled.
std::optional<std::string> armsMeet(const ArmCollider& links, const ArmMotion& a, const ArmMotion& b,
                                    double sample_step = 0.05);

}  // namespace unidiff
