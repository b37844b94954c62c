#include "unidiff/robot/kinematics.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "unidiff/common/error.hpp"

#include "kinematics_workspace.hpp"

namespace unidiff {

KinematicsWorkspace::KinematicsWorkspace(const RobotModel& model) : impl_(std::make_unique<Impl>(model)) {}
KinematicsWorkspace::~KinematicsWorkspace() = default;
KinematicsWorkspace::KinematicsWorkspace(KinematicsWorkspace&&) noexcept = default;
KinematicsWorkspace& KinematicsWorkspace::operator=(KinematicsWorkspace&&) noexcept = default;

bool KinematicsWorkspace::belongsTo(const RobotModel& model) const {
  return impl_ && impl_->model.data() == model.data();
}

namespace {

using ArmSolvers = KinematicsWorkspace::Impl::ArmSolvers;

ArmSolvers& solversAt(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const ArmJoints& q) {
  if (!ws.belongsTo(model)) throw std::invalid_argument("KinematicsWorkspace: made for another RobotModel");
  ArmSolvers& s = ws.impl().arm(arm);
  s.q.data = q;  // same size: no allocation
  return s;
}

Isometry3 toIsometry3(const KDL::Frame& F) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(F.M.data);
  T.translation() = Eigen::Map<const Eigen::Vector3d>(F.p.data);
  return T;
}

/// T := T * Rot(axis, q): rotation about an axis through T's origin.
void rotateBy(Isometry3& T, const Eigen::Vector3d& axis, bool axis_is_z, double q) {
  const double c = std::cos(q), s = std::sin(q);
  if (axis_is_z) {
    const Eigen::Vector3d x = T.linear().col(0), y = T.linear().col(1);
    T.linear().col(0) = c * x + s * y;
    T.linear().col(1) = c * y - s * x;
  } else {
    T.linear() = T.linear() * Eigen::AngleAxisd(q, axis).toRotationMatrix();
  }
}

}  // namespace

ArmKernel makeArmKernel(const RobotModel& model, Arm arm) {
  const std::string in = model.path().string();
  const urdf::ModelInterface& m = model.urdf();
  // The URDF joints from the base to the endpoint.
  std::vector<urdf::JointConstSharedPtr> joints;
  for (urdf::LinkConstSharedPtr link = m.getLink(model.tipLink(arm)); link && link->name != model.baseLink();
       link = m.getLink(link->parent_joint ? link->parent_joint->parent_link_name : std::string())) {
    if (!link->parent_joint) throw InputError(in, "link '" + link->name + "' is not below '" + model.baseLink() + "'");
    joints.insert(joints.begin(), link->parent_joint);
  }
  ArmKernel k;
  Isometry3 acc = Isometry3::Identity();
  int i = 0;
  for (const urdf::JointConstSharedPtr& j : joints) {
    acc = acc * toIsometry(j->parent_to_joint_origin_transform);
    if (j->type == urdf::Joint::FIXED) continue;
    if (i >= kArmJoints || j->name != model.jointNames(arm)[i])
      throw InputError(in, "joint '" + j->name + "' is not the arm joint expected at position " + std::to_string(i));
    k.C[i] = acc;
    k.axis[i] = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
    k.axis_is_z[i] = k.axis[i].isApprox(Eigen::Vector3d::UnitZ(), 1e-15);
    acc = Isometry3::Identity();
    ++i;
  }
  if (i != kArmJoints) throw InputError(in, "the " + std::string(armName(arm)) + " arm does not have 7 joints");
  k.C[kArmJoints] = acc;
  return k;
}

void evalArmKernel(const ArmKernel& k, const ArmJoints& q, Isometry3& T, ArmJacobian* J) {
  Eigen::Matrix<double, 3, kArmJoints> origins;
  T = k.C[0];
  for (int i = 0; i < kArmJoints; ++i) {
    if (J) {
      J->col(i).tail<3>() = T.linear() * k.axis[i];  // joint axis in base axes
      origins.col(i) = T.translation();
    }
    rotateBy(T, k.axis[i], k.axis_is_z[i], q[i]);
    T = T * k.C[i + 1];
  }
  if (J) {
    for (int i = 0; i < kArmJoints; ++i) {
      const Eigen::Vector3d w = J->col(i).tail<3>();
      J->col(i).head<3>() = w.cross(T.translation() - origins.col(i));
    }
  }
}

Isometry3 forwardKinematics(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const ArmJoints& q) {
  ArmSolvers& s = solversAt(model, ws, arm, q);
  s.fk.JntToCart(s.q, s.F);
  return toIsometry3(s.F);
}

ArmJacobian jacobian(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const ArmJoints& q) {
  ArmSolvers& s = solversAt(model, ws, arm, q);
  s.jac.JntToJac(s.q, s.J);
  return s.J.data;
}

void forwardKinematicsAndJacobian(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const ArmJoints& q,
                                  Isometry3& T_base_gripper, ArmJacobian& J) {
  if (!ws.belongsTo(model)) throw std::invalid_argument("KinematicsWorkspace: made for another RobotModel");
  evalArmKernel(ws.impl().arm(arm).kernel, q, T_base_gripper, &J);
}

}  // namespace unidiff
