#pragma once
// The Baxter robot description (models/baxter/baxter.urdf) as the kinematics
// needs it: the two 7-joint arm chains base -> <arm>_gripper, their joint
// names, limits and neutral pose, and the parsed URDF for the parts that need
// the whole robot (simulation, collision). Immutable once loaded and cheap to
// copy (the data is shared). Scratch memory for algorithms lives in a
// separate, per-thread KinematicsWorkspace (kinematics.hpp).
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <memory>
#include <string>

#include <kdl/chain.hpp>
#include <kdl/tree.hpp>
#include <urdf_model/model.h>

#include "unidiff/common/transform.hpp"

namespace unidiff {

enum class Arm { Left, Right };

/// "left" or "right": the prefix of the arm's URDF links and joints, and the
/// `arm` field of result.json.
const char* armName(Arm arm);

/// Joints per arm chain (s0 s1 e0 e1 w0 w1 w2).
inline constexpr int kArmJoints = 7;
/// Joint positions of one arm (rad), in chain order s0 s1 e0 e1 w0 w1 w2.
using ArmJoints = Eigen::Matrix<double, kArmJoints, 1>;

class RobotModel {
 public:
  /// Parses a URDF and extracts both arm chains. Throws InputError naming the
  /// file when it is missing, does not parse, or lacks the links and joints
  /// of the Baxter arms (base, <arm>_gripper, 7 revolute joints each).
  static RobotModel load(const std::filesystem::path& urdf_file);
  /// The default robot: modelsDir()/baxter/baxter.urdf.
  static RobotModel loadDefault();

  /// The file it was loaded from.
  const std::filesystem::path& path() const;
  /// Root link of the chains ("base").
  const std::string& baseLink() const;
  /// Endpoint (grasp frame) link of an arm ("left_gripper" / "right_gripper").
  const std::string& tipLink(Arm arm) const;

  /// KDL chain base -> <arm>_gripper: the fixed segments plus the 7 arm
  /// joints (the fingers are not in it).
  const KDL::Chain& chain(Arm arm) const;
  /// The whole robot as a KDL tree rooted at baseLink().
  const KDL::Tree& tree() const;
  /// Joint names in chain order ("left_s0", ..., "left_w2").
  const std::array<std::string, kArmJoints>& jointNames(Arm arm) const;
  /// Joint limits (rad) from the URDF, chain order.
  const ArmJoints& lowerLimits(Arm arm) const;
  const ArmJoints& upperLimits(Arm arm) const;
  /// Baxter's usual "neutral" pose (rad): s1 -0.55, e1 0.75, w1 1.26, others
  /// 0; elbows bent, grippers in front and out to the sides (about x 0.65,
  /// |y| 0.84, z 0.06 m) pointing down, every joint at least 0.23 of its range
  /// from a limit. The IK's default seed.
  const ArmJoints& neutral(Arm arm) const;
  /// True when every entry is finite and within [lower, upper] (+ `tol` rad).
  bool withinLimits(Arm arm, const ArmJoints& q, double tol = 0.0) const;

  /// The parsed URDF (links, joints, geometry, inertia, mimic joints).
  const urdf::ModelInterface& urdf() const;
  std::shared_ptr<const urdf::ModelInterface> urdfShared() const;

  struct Data;  ///< the shared, immutable contents (defined in robot_model.cpp)
  /// Identity of the loaded data, so that a workspace can check it belongs to this model.
  const Data* data() const { return data_.get(); }

 private:
  explicit RobotModel(std::shared_ptr<const Data> data) : data_(std::move(data)) {}
  std::shared_ptr<const Data> data_;
};

/// Builds a KDL tree from a parsed URDF (what kdl_parser does, without ROS):
/// one segment per link, named after the link, with its parent joint
/// (revolute/continuous -> rotation, prismatic -> translation, fixed -> none)
/// and its inertia. Throws InputError naming `input` on floating/planar joints.
KDL::Tree kdlTreeFromUrdf(const urdf::ModelInterface& model, const std::string& input);

/// A URDF origin (position + quaternion) as a rigid transform.
Isometry3 toIsometry(const urdf::Pose& p);

}  // namespace unidiff
