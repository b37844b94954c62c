#pragma once
// Inverse kinematics of one Baxter arm for a full 6-DoF endpoint pose.
// Each attempt runs a few damped Gauss-Newton steps (clamped to the limits),
// then NLopt's SLSQP on a smooth pose-error cost with its analytic gradient
// (from the Jacobian) and the joint limits as bounds. Attempt 0 starts from
// the caller's seed (or the neutral pose); further attempts from random
// seeds drawn uniformly within the limits, until solved, out of restarts or
// out of time. The answer is always within the limits.
#include <Eigen/Core>
#include <cstdint>

#include "unidiff/common/transform.hpp"
#include "unidiff/robot/kinematics.hpp"
#include "unidiff/robot/robot_model.hpp"

namespace unidiff {

struct IkConfig {
  /// Budget of one solve, all attempts together (ms of the calling thread's
  /// CPU time, so that preemption on a busy machine does not cut solves
  /// short). When it is spent the best point so far is returned.
  double time_budget_ms = 5.0;
  /// Random restarts after the seeded attempt (0 = the seeded attempt only).
  /// Restarts, not time, bind in tests and wherever results must reproduce.
  int max_restarts = 30;
  /// Damped Gauss-Newton iterations at the start of each attempt (0 = NLopt only).
  int newton_iterations = 20;
  /// NLopt cost evaluations (FK + Jacobian) per attempt, after the Newton steps.
  int max_evaluations_per_attempt = 100;
  /// Solved when the endpoint is within this distance of the target (m) ...
  double position_tolerance = 5e-4;
  /// ... and within this rotation angle of the target orientation (rad).
  double orientation_tolerance = 5e-3;
  /// Weight of orientation against position (m/rad): the cost is
  /// |p - p*|^2 + w^2 (3 - trace(R R*^T)), about |dp|^2 + (w dtheta)^2.
  double orientation_weight = 0.2;
  /// Seed of the random restarts; the same seed gives the same sequence.
  std::uint64_t seed = 1;
};

enum class IkStatus {
  Solved,        ///< within both tolerances
  NotConverged,  ///< best effort above a tolerance (e.g. an unreachable target); q still within limits
  InvalidInput,  ///< target or seed non-finite, or the target's rotation not a rotation
};

/// "solved", "not_converged", "invalid_input".
const char* ikStatusName(IkStatus status);

struct IkResult {
  IkStatus status = IkStatus::InvalidInput;
  ArmJoints q = ArmJoints::Zero();  ///< joint positions (rad, chain order), always finite and within limits
  double position_error = 0;        ///< |p(q) - p_target| (m); +inf for InvalidInput
  double orientation_error = 0;     ///< angle between R(q) and R_target (rad); +inf for InvalidInput
  int restarts = 0;                 ///< random restarts used (0: solved from the seed)
  int evaluations = 0;              ///< FK evaluations, all attempts
  double time_ms = 0;               ///< wall-clock time of the solve (ms)
  bool solved() const { return status == IkStatus::Solved; }
};

/// Joint positions that put `arm`'s endpoint frame (<arm>_gripper, the grasp
/// frame) at `T_base_target`. `q_seed` (rad, chain order; clamped into the
/// limits) is the first start, the neutral pose when null. An expected
/// failure is a status (NotConverged with the best residuals, InvalidInput);
/// std::invalid_argument is thrown for a nonsensical config (non-positive
/// tolerance, budget, evaluations or weight, negative counts) or a
/// workspace made for another model.
IkResult solveIk(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const Isometry3& T_base_target,
                 const IkConfig& cfg = IkConfig(), const ArmJoints* q_seed = nullptr);

/// Smallest normalised distance of `q` to a joint limit,
/// min_i min(q_i - lo_i, hi_i - q_i) / (hi_i - lo_i), in [0, 0.5]: 0 at or
/// beyond a limit (or for non-finite q), 0.5 with every joint mid-range.
double jointLimitMargin(const RobotModel& model, Arm arm, const ArmJoints& q);

}  // namespace unidiff
