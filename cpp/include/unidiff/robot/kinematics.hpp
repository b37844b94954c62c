#pragma once
// Forward kinematics and the geometric Jacobian of the Baxter arms (KDL).
// Model / workspace split: RobotModel is immutable and shared; each thread
// makes its own KinematicsWorkspace (solver objects and scratch memory for
// both arms, including the IK optimiser's) and passes it to the free
// functions. A workspace keeps its model's data alive.
#include <Eigen/Core>
#include <memory>

#include "unidiff/common/transform.hpp"
#include "unidiff/robot/robot_model.hpp"

namespace unidiff {

/// Geometric Jacobian of one arm: rows (v; w) = linear velocity of the
/// endpoint (m/s per rad/s) and angular velocity (rad/s per rad/s), both in
/// base-frame axes, reference point at the endpoint <arm>_gripper.
using ArmJacobian = Eigen::Matrix<double, 6, kArmJoints>;

class KinematicsWorkspace {
 public:
  /// Scratch for `model`; use it with that model only, from one thread at a time.
  explicit KinematicsWorkspace(const RobotModel& model);
  ~KinematicsWorkspace();
  KinematicsWorkspace(KinematicsWorkspace&&) noexcept;
  KinematicsWorkspace& operator=(KinematicsWorkspace&&) noexcept;
  KinematicsWorkspace(const KinematicsWorkspace&) = delete;
  KinematicsWorkspace& operator=(const KinematicsWorkspace&) = delete;

  /// True when this workspace was made for `model` (or a copy of it).
  bool belongsTo(const RobotModel& model) const;

  struct Impl;  ///< solver objects; defined in the library's sources
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// T_base_gripper: pose of the arm's endpoint (grasp) frame in the base frame
/// for joint positions `q` (rad, chain order). No allocation. Throws
/// std::invalid_argument when `ws` belongs to another model.
Isometry3 forwardKinematics(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const ArmJoints& q);

/// The geometric Jacobian (see ArmJacobian) at `q` (rad). No allocation.
ArmJacobian jacobian(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const ArmJoints& q);

/// Both at once, for optimisers that need the pose and its derivative
/// together: one pass over the chain folded into constant transforms around
/// the joint rotations (built from the URDF when the workspace is made),
/// several times cheaper than the two KDL solvers and equal to them to
/// round-off (checked in the tests). No allocation.
void forwardKinematicsAndJacobian(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const ArmJoints& q,
                                  Isometry3& T_base_gripper, ArmJacobian& J);

}  // namespace unidiff
