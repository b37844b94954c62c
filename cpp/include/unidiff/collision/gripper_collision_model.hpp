#pragma once
// The gripper as FCL geometry: one fcl::Boxd per collision box of the
// GripperModel (pads, fingers, palm, hand, wrist). The model is immutable and
// shared; a PlacedGripper is the per-thread workspace that holds the boxes at
// one pose T_base_grasp and one pad gap.
#include <fcl/fcl.h>

#include <memory>
#include <string>
#include <vector>

#include "unidiff/common/transform.hpp"
#include "unidiff/robot/gripper.hpp"

namespace unidiff {

class GripperCollisionModel {
 public:
  explicit GripperCollisionModel(GripperModel gripper);

  const GripperModel& gripper() const { return gripper_; }
  std::size_t numBoxes() const { return geometry_.size(); }
  /// FCL geometry of box `i` (full edge lengths as in the GripperModel, m).
  const std::shared_ptr<fcl::Boxd>& geometry(std::size_t i) const { return geometry_[i]; }
  /// Half edge lengths (m) of box `i` along its own axes (= the grasp frame's).
  const Eigen::Vector3d& halfExtents(std::size_t i) const { return half_[i]; }
  const std::string& boxName(std::size_t i) const { return gripper_.boxes()[i].name; }
  /// Pose of box `i`'s centre in the grasp frame at pad gap `width` (m, clamped
  /// to [widthMin, widthMax]).
  Isometry3 T_grasp_box(std::size_t i, double width) const { return gripper_.T_grasp_box(gripper_.boxes()[i], width); }

 private:
  GripperModel gripper_;
  std::vector<std::shared_ptr<fcl::Boxd>> geometry_;
  std::vector<Eigen::Vector3d> half_;
};

/// An FCL collision object for a box whose world AABB is the tight one of the
/// rotated box (FCL's own computeAABB() uses the bounding sphere's cube once
/// the object is rotated, several times larger for the long wrist box, which
/// makes every broadphase query visit many more candidates).
class BoxCollisionObject : public fcl::CollisionObjectd {
 public:
  BoxCollisionObject(const std::shared_ptr<fcl::Boxd>& box, const Eigen::Vector3d& half_extents);
  /// Sets the pose of the box centre and its tight AABB, grown by `margin` (m) on every side.
  void setPose(const Isometry3& T_base_box, double margin = 0.0);
  const Eigen::Vector3d& halfExtents() const { return half_; }

 private:
  Eigen::Vector3d half_;
};

/// The gripper's boxes at one pose: a mutable workspace, one per thread.
class PlacedGripper {
 public:
  explicit PlacedGripper(const GripperCollisionModel& model);

  /// Places the gripper: grasp frame at `T_base_grasp` (base frame), pads
  /// `width` m apart (clamped to the gripper's range). `margin` (m) grows the
  /// boxes' AABBs only (for broadphase queries against inflated geometry).
  /// Throws InputError when the pose or the width is not finite.
  void place(const Isometry3& T_base_grasp, double width, double margin = 0.0);

  const GripperCollisionModel& model() const { return *model_; }
  std::size_t numBoxes() const { return boxes_.size(); }
  /// Box `i` as an FCL object at its base-frame pose (userData = the box index).
  BoxCollisionObject& box(std::size_t i) { return boxes_[i]; }
  const BoxCollisionObject& box(std::size_t i) const { return boxes_[i]; }
  /// Union of the boxes' AABBs in the base frame (m).
  const fcl::AABBd& aabb() const { return aabb_; }
  const Isometry3& T_base_grasp() const { return T_base_grasp_; }
  double width() const { return width_; }

 private:
  const GripperCollisionModel* model_;
  std::vector<BoxCollisionObject> boxes_;
  fcl::AABBd aabb_;
  Isometry3 T_base_grasp_ = Isometry3::Identity();
  double width_ = 0;
};

}  // namespace unidiff
