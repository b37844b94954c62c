#include "unidiff/robot/cartesian_path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace unidiff {

CartesianPath cartesianPath(const RobotModel& robot, KinematicsWorkspace& ws, Arm arm, const Isometry3& T_base_start,
                            const ArmJoints& q_start, const Eigen::Vector3d& offset, double step, const IkConfig& cfg) {
  if (!(step > 0)) throw std::invalid_argument("cartesianPath: step must be positive");
  const int n = std::max(1, static_cast<int>(std::ceil(offset.norm() / step)));
  IkConfig seeded_only = cfg;
  seeded_only.max_restarts = 0;
  CartesianPath path;
  path.waypoints.reserve(n + 1);
  path.waypoints.push_back(q_start);
  for (int i = 1; i <= n; ++i) {
    Isometry3 T = T_base_start;
    T.translation() += (static_cast<double>(i) / n) * offset;
    const IkResult r = solveIk(robot, ws, arm, T, seeded_only, &path.waypoints.back());
    path.solved = path.solved && r.solved();
    path.waypoints.push_back(r.q);
  }
  return path;
}

std::pair<ArmJoints, ArmJoints> alongWaypoints(const std::vector<ArmJoints>& waypoints, double s) {
  if (waypoints.size() < 2) return {waypoints.front(), ArmJoints::Zero()};
  if (waypoints.size() == 2) {  // the straight line, exactly
    const ArmJoints delta = waypoints[1] - waypoints[0];
    return {waypoints[0] + std::clamp(s, 0.0, 1.0) * delta, delta};
  }
  const int last = static_cast<int>(waypoints.size()) - 1;
  const double u = std::clamp(s, 0.0, 1.0) * last;
  const int i = std::min(static_cast<int>(u), last - 1);
  // Catmull-Rom tangents (per segment of s): central differences, one-sided at the ends.
  auto tangent = [&](int k) -> ArmJoints {
    if (k == 0) return waypoints[1] - waypoints[0];
    if (k == last) return waypoints[last] - waypoints[last - 1];
    return 0.5 * (waypoints[k + 1] - waypoints[k - 1]);
  };
  const ArmJoints &p0 = waypoints[i], &p1 = waypoints[i + 1];
  const ArmJoints m0 = tangent(i), m1 = tangent(i + 1);
  const double t = u - i, t2 = t * t, t3 = t2 * t;
  const ArmJoints q = (2 * t3 - 3 * t2 + 1) * p0 + (t3 - 2 * t2 + t) * m0 + (-2 * t3 + 3 * t2) * p1 + (t3 - t2) * m1;
  const ArmJoints dq_du = (6 * t2 - 6 * t) * p0 + (3 * t2 - 4 * t + 1) * m0 + (-6 * t2 + 6 * t) * p1 + (3 * t2 - 2 * t) * m1;
  return {q, last * dq_du};
}

double deviationFromLine(const RobotModel& robot, KinematicsWorkspace& ws, Arm arm,
                         const std::vector<ArmJoints>& waypoints, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                         int samples_per_segment) {
  const Eigen::Vector3d axis = to - from;
  const double length2 = axis.squaredNorm();
  const int samples = std::max(1, samples_per_segment * static_cast<int>(waypoints.size() - 1));
  double worst = 0;
  for (int k = 0; k <= samples; ++k) {
    const Eigen::Vector3d p =
        forwardKinematics(robot, ws, arm, alongWaypoints(waypoints, static_cast<double>(k) / samples).first).translation();
    const double t = length2 > 0 ? std::clamp((p - from).dot(axis) / length2, 0.0, 1.0) : 0.0;
    worst = std::max(worst, (p - (from + t * axis)).norm());
  }
  return worst;
}

}  // namespace unidiff
