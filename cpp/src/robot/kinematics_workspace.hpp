#pragma once
// Private to the library: what a KinematicsWorkspace holds. Shared by
// kinematics.cpp and inverse_kinematics.cpp.
#include <array>
#include <memory>

#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <nlopt.h>

#include "unidiff/robot/kinematics.hpp"

namespace unidiff {

/// The arm chain folded into 8 constant transforms around the 7 joint
/// rotations, T_base_gripper(q) = C0 R1(q1) C1 ... R7(q7) C7, built from the
/// URDF joints (fixed joints merged). Forward kinematics and the Jacobian in
/// one pass, about 5x cheaper than KDL's two solvers; checked against them
/// in the tests.
struct ArmKernel {
  std::array<Isometry3, kArmJoints + 1> C;
  std::array<Eigen::Vector3d, kArmJoints> axis;  ///< unit joint axes in the joint frames
  std::array<bool, kArmJoints> axis_is_z{};      ///< axis == (0 0 1): the fast path
};

/// Builds the kernel of `arm` from the model's URDF.
ArmKernel makeArmKernel(const RobotModel& model, Arm arm);
/// T_base_gripper at q, and the geometric Jacobian (rows v; w, base axes,
/// reference point at the endpoint) when J is not null.
void evalArmKernel(const ArmKernel& k, const ArmJoints& q, Isometry3& T_base_gripper, ArmJacobian* J);

struct KinematicsWorkspace::Impl {
  struct ArmSolvers {
    ArmSolvers(const RobotModel& model, Arm arm)
        : fk(model.chain(arm)), jac(model.chain(arm)), q(kArmJoints), J(kArmJoints),
          kernel(makeArmKernel(model, arm)) {}
    ~ArmSolvers() {
      if (opt) nlopt_destroy(opt);
    }
    ArmSolvers(const ArmSolvers&) = delete;
    ArmSolvers& operator=(const ArmSolvers&) = delete;

    KDL::ChainFkSolverPos_recursive fk;
    KDL::ChainJntToJacSolver jac;
    KDL::JntArray q;       ///< joint positions handed to KDL (rad)
    KDL::Jacobian J;       ///< KDL's Jacobian output
    KDL::Frame F;          ///< KDL's FK output
    ArmKernel kernel;      ///< the fused FK + Jacobian
    nlopt_opt opt = nullptr;  ///< the IK optimiser, made on first use (inverse_kinematics.cpp)
  };

  explicit Impl(const RobotModel& m)
      : model(m),
        arms{std::make_unique<ArmSolvers>(m, Arm::Left), std::make_unique<ArmSolvers>(m, Arm::Right)} {}

  ArmSolvers& arm(Arm a) { return *arms[a == Arm::Left ? 0 : 1]; }

  RobotModel model;  ///< a copy (shared data): keeps the chains the solvers refer to alive
  std::array<std::unique_ptr<ArmSolvers>, 2> arms;
};

}  // namespace unidiff
