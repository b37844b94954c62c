#include "unidiff/sim/grasp_plan.hpp"

#include <cmath>

#include "unidiff/common/error.hpp"

namespace unidiff {

namespace {

ArmJoints jointsFromJson(const Json& grasp, const char* key, const RobotModel& robot, Arm arm, const std::string& where) {
  const Json& joints = requireKey(grasp, key, where);
  ArmJoints q;
  for (int k = 0; k < kArmJoints; ++k) {
    const std::string& name = robot.jointNames(arm)[static_cast<std::size_t>(k)];
    q[k] = requireNumber(joints, name, where + " " + key);
  }
  // A small tolerance: the planner's joints are within the limits to round-off.
  if (!robot.withinLimits(arm, q, 1e-6)) throw InputError(where, std::string(key) + " outside the joint limits");
  return q;
}

}  // namespace

GraspPlan graspPlanFromJson(const Json& result, const RobotModel& robot, const std::string& input) {
  requireTypeVersion(result, "unidiffgrasp.result", 1, input);
  const std::string status = requireString(result, "status", input);
  if (status != "ok") {
    const std::string reason = result.contains("reason") && result["reason"].is_string() ? result["reason"].get<std::string>() : "";
    throw InputError(input, "status is \"" + status + "\", nothing to execute" + (reason.empty() ? "" : " (" + reason + ")"));
  }
  GraspPlan plan;
  const std::string mode = requireString(result, "mode", input);
  if (mode != "single" && mode != "dual") throw InputError(input, "mode must be \"single\" or \"dual\", not \"" + mode + "\"");
  plan.dual = mode == "dual";
  const Json& grasps = requireKey(result, "grasps", input);
  const std::size_t n = plan.dual ? 2 : 1;
  if (!grasps.is_array() || grasps.size() < n) throw InputError(input, "grasps: expected at least " + std::to_string(n));
  for (std::size_t i = 0; i < n; ++i) {
    const Json& g = grasps[i];
    const std::string where = input + " (grasps[" + std::to_string(i) + "])";
    ArmGrasp a;
    const std::string arm = requireString(g, "arm", where);
    if (arm != "left" && arm != "right") throw InputError(where, "arm must be \"left\" or \"right\"");
    a.arm = arm == "left" ? Arm::Left : Arm::Right;
    if (plan.dual && a.arm != (i == 0 ? Arm::Left : Arm::Right)) throw InputError(where, "dual mode wants left then right");
    a.T_base_grasp = toIsometry(requireMatrix4(g, "T_base_grasp", where), where + " T_base_grasp");
    a.width = requireNumber(g, "width", where);
    a.open_width = requireNumber(g, "open_width", where);
    if (!(a.width > 0 && a.open_width >= a.width)) throw InputError(where, "need 0 < width <= open_width");
    a.grasp = jointsFromJson(g, "joint_positions", robot, a.arm, where);
    a.pregrasp = jointsFromJson(g, "pregrasp_joint_positions", robot, a.arm, where);
    if (g.contains("via_joint_positions")) a.via = jointsFromJson(g, "via_joint_positions", robot, a.arm, where);
    plan.grasps.push_back(a);
  }
  return plan;
}

GraspPlan readGraspPlan(const std::filesystem::path& result_file, const RobotModel& robot) {
  return graspPlanFromJson(readJsonFile(result_file), robot, result_file.string());
}

}  // namespace unidiff
