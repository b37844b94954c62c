#pragma once
// A straight-line move of an arm's grasp frame, as joints: IK at waypoints
// along the line, each seeded at the one before, so that a smooth curve
// through the waypoints' joints keeps the frame within a fraction of a
// millimetre of the line. A single joint-space move between the ends
// does not: its endpoint bows off the line by centimetres, and when two arms
// hold one rigid object their grippers' bows differ and wrench the object
// in the pads (the dual-arm lift).
#include <vector>

#include <Eigen/Core>

#include "unidiff/common/transform.hpp"
#include "unidiff/robot/inverse_kinematics.hpp"
#include "unidiff/robot/kinematics.hpp"

namespace unidiff {

struct CartesianPath {
  std::vector<ArmJoints> waypoints;  ///< from the start joints to the end, the line's ends included
  bool solved = true;                ///< every waypoint's IK solved (else its best effort is in waypoints)
};

/// Joints that move `arm`'s grasp frame from `T_base_start` (reached with
/// `q_start`) by `offset` (m, base frame), its orientation held, in
/// ceil(|offset| / step) equal steps. Waypoint IK attempts are seeded only
/// (cfg.max_restarts is ignored): a random restart could jump to another
/// branch between neighbouring waypoints. std::invalid_argument for a step
/// that is not positive.
CartesianPath cartesianPath(const RobotModel& robot, KinematicsWorkspace& ws, Arm arm, const Isometry3& T_base_start,
                            const ArmJoints& q_start, const Eigen::Vector3d& offset, double step, const IkConfig& cfg);

/// The joints at `s` in [0, 1] on the Catmull-Rom spline through
/// `waypoints` spaced evenly in s, and their rate d q / d s. The rate is
/// continuous at the waypoints (a polyline's would jump at each, jerking
/// what the gripper holds); two waypoints give the straight line between them.
std::pair<ArmJoints, ArmJoints> alongWaypoints(const std::vector<ArmJoints>& waypoints, double s);

/// Largest distance (m) of `arm`'s grasp frame from the segment
/// `from`-`to` (base frame) while its joints follow alongWaypoints,
/// sampled at `samples_per_segment` points per pair of neighbours.
double deviationFromLine(const RobotModel& robot, KinematicsWorkspace& ws, Arm arm,
                         const std::vector<ArmJoints>& waypoints, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                         int samples_per_segment = 20);

}  // namespace unidiff
