#pragma once
// Two grippers against each other (dual arm): every box of one against every
// box of the other, FCL's exact box-box test, optionally with a clearance.
#include "unidiff/collision/gripper_collision_model.hpp"

namespace unidiff {

/// True when the two placed grippers overlap, touch, or come closer than
/// `clearance` (m, >= 0; CollisionConfig::dual_clearance). Throws InputError
/// on a negative or non-finite clearance.
bool grippersCollide(const PlacedGripper& a, const PlacedGripper& b, double clearance = 0.0);

/// The same from poses: gripper `a` with its grasp frame at `T_base_grasp_a`
/// and pads `width_a` m apart, gripper `b` likewise (the models may be the same).
bool grippersCollide(const GripperCollisionModel& a, const Isometry3& T_base_grasp_a, double width_a,
                     const GripperCollisionModel& b, const Isometry3& T_base_grasp_b, double width_b,
                     double clearance = 0.0);

/// Smallest distance (m) between the two grippers' boxes; 0 when they touch or overlap.
double grippersDistance(const PlacedGripper& a, const PlacedGripper& b);

}  // namespace unidiff
