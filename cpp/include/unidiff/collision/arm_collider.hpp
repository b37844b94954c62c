#pragma once
// An arm's links against the scene cloud, along the path the robot will
// move: the URDF's collision cylinders of the arm chain (shoulders to
// gripper base) as capsules, and the open gripper's boxes, each point of the
// scene cloud within one (plus a margin) a hit. The planner checks the
// gripper at the grasp; this checks the arm, and the gripper on its way to
// the pre-grasp, at every joint configuration on the way there, so that an
// elbow sweeping through the target or a distractor, or fingers coming down
// onto a pot's rim, are found before the robot moves. The robot's own body
// (the URDF's collision boxes on links fixed to the base: the torso) is an
// obstacle too, for every link that does not already touch it with the arm
// at zero (a link mounted on the body; on the Baxter none is): a forearm
// folded against the torso would stall the arm on its way.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "unidiff/robot/gripper.hpp"
#include "unidiff/robot/robot_model.hpp"

namespace unidiff {

struct ArmColliderConfig {
  bool enabled = true;
  double margin = 0.005;   ///< m added to every link radius
  int allowed_points = 3;  ///< scene points inside the links still counted as free (flying pixels)
};

/// One link's collision capsule, placed (base frame).
struct LinkCapsule {
  std::string link;
  Eigen::Vector3d a, b;  ///< axis end points (m)
  double radius = 0;     ///< m, margin included
  bool beyond_wrist = false;  ///< the hand and the gripper base
  bool checks_body = true;    ///< tested against the robot's body boxes
};

/// A collision box of a link fixed to the base (base frame).
struct BodyBox {
  std::string link;
  Isometry3 T_base_box = Isometry3::Identity();
  Isometry3 T_box_base = Isometry3::Identity();    ///< its inverse, for the checks along a path
  Eigen::Vector3d half = Eigen::Vector3d::Zero();  ///< half extents (m)
};

class ArmCollider {
 public:
  /// The scene cloud in the base frame (NaN points are skipped; it is
  /// copied). With `gripper`, its boxes at the open width are checked too.
  ArmCollider(const RobotModel& robot, const pcl::PointCloud<pcl::PointXYZ>& scene_base, const ArmColliderConfig& cfg,
              const GripperModel* gripper = nullptr);

  /// The first link (or "gripper <box>") of `arm` at `q` that holds more than
  /// allowed_points scene points, or "<link> against <body link>" for a link
  /// within margin of the robot's body; nullopt when none is. With `up_to_wrist`,
  /// the hand, the gripper base and the gripper are left out (the final
  /// approach, where the gripper check at the grasp covers them and the
  /// object is meant to be near).
  std::optional<std::string> hit(Arm arm, const ArmJoints& q, bool up_to_wrist = false) const;

  /// Every link capsule of `arm` at `q`, shoulder first.
  std::vector<LinkCapsule> capsules(Arm arm, const ArmJoints& q) const;
  bool enabled() const { return cfg_.enabled; }
  /// The robot's body boxes the arm links are checked against.
  const std::vector<BodyBox>& body() const { return body_; }

 private:
  struct Capsule {
    std::size_t segment = 0;  ///< index into the chain's segments (the link frame after it)
    LinkCapsule local;        ///< in that link's frame
  };
  /// The grasp frame (the chain's end) and the capsules at `q`.
  std::vector<LinkCapsule> place(Arm arm, const ArmJoints& q, Isometry3* T_base_grasp) const;
  std::optional<std::string> gripperHit(const Isometry3& T_base_grasp) const;
  std::optional<std::string> bodyHit(const LinkCapsule& c) const;

  const RobotModel& robot_;
  const GripperModel* gripper_ = nullptr;
  ArmColliderConfig cfg_;
  std::vector<Capsule> capsules_[2];
  std::vector<BodyBox> body_;
  pcl::PointCloud<pcl::PointXYZ>::Ptr points_;
  std::shared_ptr<pcl::KdTreeFLANN<pcl::PointXYZ>> tree_;
};

}  // namespace unidiff
