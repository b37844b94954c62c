#pragma once
// What a result.json asks the robot to do: for each arm used, the grasp and
// pre-grasp joints and the gripper openings. Single mode executes grasps[0];
// dual mode grasps[0] (left) and grasps[1] (right) together.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "unidiff/common/transform.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/robot/robot_model.hpp"

namespace unidiff {

struct ArmGrasp {
  Arm arm = Arm::Left;
  Isometry3 T_base_grasp = Isometry3::Identity();
  double width = 0;       ///< pad gap expected at contact (m)
  double open_width = 0;  ///< opening the gripper approaches with (m)
  ArmJoints grasp = ArmJoints::Zero();     ///< joints at the grasp (rad, chain order)
  ArmJoints pregrasp = ArmJoints::Zero();  ///< joints at the pre-grasp
  std::optional<ArmJoints> via;            ///< joints at the planner's via pose (absent: the simulator finds one)
};

struct GraspPlan {
  bool dual = false;
  std::vector<ArmGrasp> grasps;  ///< one (single) or two, left then right (dual)
};

/// The plan in a result document. Throws InputError naming `input` when it
/// is not a unidiffgrasp.result v1, its status is not "ok" (the reason is
/// quoted), grasps are missing or of the wrong arms, or a joint of the arm
/// is missing, non-finite or outside the URDF limits.
GraspPlan graspPlanFromJson(const Json& result, const RobotModel& robot, const std::string& input);
/// The same from a file (InputError naming it when missing or not JSON).
GraspPlan readGraspPlan(const std::filesystem::path& result_file, const RobotModel& robot);

}  // namespace unidiff
