#include "unidiff/robot/approach_path.hpp"

#include <algorithm>
#include <cmath>

namespace unidiff {

std::optional<ArmJoints> solveVia(const RobotModel& robot, KinematicsWorkspace& ws, Arm arm,
                                  const Isometry3& T_base_pregrasp, const ArmJoints& q_pregrasp,
                                  const ApproachConfig& cfg, const IkConfig& ik) {
  if (!(cfg.via_height > 0)) return std::nullopt;
  Isometry3 T = T_base_pregrasp;
  T.translation().z() += cfg.via_height;
  IkConfig seeded_only = ik;
  seeded_only.max_restarts = 0;
  const IkResult r = solveIk(robot, ws, arm, T, seeded_only, &q_pregrasp);
  if (!r.solved() || (r.q - q_pregrasp).cwiseAbs().maxCoeff() > cfg.max_joint_move) return std::nullopt;
  return r.q;
}

const char* toString(PathLeg leg) {
  switch (leg) {
    case PathLeg::ToVia: return "to the via pose";
    case PathLeg::ToPregrasp: return "to the pre-grasp";
    case PathLeg::Approach: return "approach";
  }
  return "?";
}

bool walkPath(const ApproachPath& path, const ApproachConfig& cfg,
              const std::function<bool(const ArmJoints&, PathLeg leg)>& visit) {
  auto walk = [&](const ArmJoints& from, const ArmJoints& to, PathLeg leg, bool include_start) {
    const double span = (to - from).cwiseAbs().maxCoeff();
    const int n = std::max(1, static_cast<int>(std::ceil(span / std::max(cfg.sample_step, 1e-6))));
    for (int i = include_start ? 0 : 1; i <= n; ++i) {
      if (!visit(from + (static_cast<double>(i) / n) * (to - from), leg)) return false;
    }
    return true;
  };
  const ArmJoints& before_pre = path.via ? *path.via : path.start;
  if (path.via && !walk(path.start, *path.via, PathLeg::ToVia, true)) return false;
  if (!walk(before_pre, path.pregrasp, PathLeg::ToPregrasp, !path.via)) return false;
  return walk(path.pregrasp, path.grasp, PathLeg::Approach, false);
}

}  // namespace unidiff
