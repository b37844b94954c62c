#pragma once
// The Baxter as one Featherstone btMultiBody with a fixed base, built from the
// parsed URDF (RobotModel::urdf()): links joined by fixed joints are merged
// into one multibody link (masses, centres of mass and inertias combined,
// collision shapes in one compound), each revolute / prismatic joint is a
// multibody joint with its URDF limits and a position servo:
//   - a Bullet velocity motor asking for v = v_ref + gain (q_ref - q) / dt,
//     its force limited to the URDF effort (arms) or gripper.json's
//     finger_effort (fingers), and
//   - feed-forward gravity compensation (applyGravityCompensation()).
// Links collide with each other except with the links at most two joints
// above or below them (parent and grandparent): the URDF's primitives are
// coarser than the real links and overlap there within the joint limits.
#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "unidiff/robot/gripper.hpp"
#include "unidiff/robot/robot_model.hpp"
#include "unidiff/sim/sim_world.hpp"

class btMultiBody;
class btMultiBodyLinkCollider;
class btMultiBodyJointMotor;
class btMultiBodyConstraint;
class btCollisionShape;

namespace unidiff {

class BaxterMultiBody {
 public:
  /// Adds the robot to `world` at the base frame (= world frame), every arm at
  /// its neutral pose and both grippers fully open; each finger pushes with at
  /// most the gripper's finger effort (N). Throws InputError naming the URDF
  /// for a geometry it cannot build (meshes) or a moving link without mass.
  BaxterMultiBody(SimWorld& world, const RobotModel& robot, const GripperModel& gripper);
  /// Removes the robot from the world.
  ~BaxterMultiBody();
  BaxterMultiBody(const BaxterMultiBody&) = delete;
  BaxterMultiBody& operator=(const BaxterMultiBody&) = delete;

  /// Puts the arm at `q` at rest (no dynamics) and holds it there.
  void resetArm(Arm arm, const ArmJoints& q);
  /// Servo reference of the arm: position (rad) and velocity (rad/s).
  void setArmTarget(Arm arm, const ArmJoints& q, const ArmJoints& qd);
  /// The arm's current joint positions (rad).
  ArmJoints armJoints(Arm arm) const;

  /// Puts the fingers `width` m apart (pad gap) at rest and holds them there.
  void resetGripper(Arm arm, double width);
  /// Servo reference of the pad gap (m; clamped to the gripper's range) and
  /// its rate (m/s). A reference narrower than the object makes the fingers
  /// squeeze it with their force limit.
  void setGripperTarget(Arm arm, double width, double width_rate);
  /// The current pad gap (m).
  double gripperWidth(Arm arm) const;
  /// How far the finger on `side` (+1: +y of the grasp frame, -1: -y) stands
  /// open from its closed position (m, 0 to the finger's travel).
  double fingerOpening(Arm arm, int side) const;

  /// Joint torques that cancel gravity on the robot's own links at its current
  /// pose, added for the next step only (call it before every step).
  void applyGravityCompensation();

  /// World pose of any URDF link (e.g. "left_gripper", the grasp frame) as
  /// the multibody has it now.
  Isometry3 linkPose(const std::string& urdf_link) const;
  /// The collision object of the finger on `side` (+1: the +y finger of the
  /// grasp frame, -1: the -y finger), pad included.
  const btCollisionObject* finger(Arm arm, int side) const;
  /// The URDF link that heads the multibody link of `collider` (fixed links merged into it), or "" when
  /// `collider` is not the robot's.
  std::string linkName(const btCollisionObject* collider) const;
  /// Every collision object of the robot (base first), for contact queries and drawing.
  std::vector<const btCollisionObject*> colliders() const;

  const btMultiBody& body() const { return *body_; }

 private:
  struct LinkGroup;
  struct ArmIndices {
    std::array<int, kArmJoints> joints{};  ///< multibody link index of each arm joint, chain order
    int finger_pos_y = -1, finger_neg_y = -1;  ///< links of the fingers on +y / -y of the grasp frame
    double finger_sign_pos_y = 1, finger_sign_neg_y = 1;  ///< d(opening of that finger)/d(joint position)
  };
  int fingerJoint(Arm arm, int side) const;
  void setJoint(int link, double q);
  void setMotor(int link, double q, double qd, double gain);
  void updateLinkTransforms() const;

  SimWorld& world_;
  GripperModel gripper_;
  std::unique_ptr<btMultiBody> body_;
  std::vector<std::unique_ptr<LinkGroup>> groups_;  ///< [0] the base, then link i + 1
  std::map<std::string, std::pair<int, Isometry3>> urdf_links_;  ///< link -> (group, T_group_link)
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders_;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> limits_;
  std::vector<std::unique_ptr<btMultiBodyJointMotor>> motors_;  ///< per link, null for none
  std::array<ArmIndices, 2> arms_;
};

}  // namespace unidiff
