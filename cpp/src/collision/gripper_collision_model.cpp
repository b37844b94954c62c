#include "unidiff/collision/gripper_collision_model.hpp"

#include <cmath>
#include <cstdint>

#include "unidiff/common/error.hpp"

namespace unidiff {

GripperCollisionModel::GripperCollisionModel(GripperModel gripper) : gripper_(std::move(gripper)) {
  if (gripper_.boxes().empty()) throw InputError(gripper_.name(), "gripper has no collision boxes");
  geometry_.reserve(gripper_.boxes().size());
  half_.reserve(gripper_.boxes().size());
  for (const GripperBox& b : gripper_.boxes()) {
    auto box = std::make_shared<fcl::Boxd>(b.size);
    box->computeLocalAABB();
    geometry_.push_back(std::move(box));
    half_.push_back(b.size / 2);
  }
}

BoxCollisionObject::BoxCollisionObject(const std::shared_ptr<fcl::Boxd>& box, const Eigen::Vector3d& half_extents)
    : fcl::CollisionObjectd(box), half_(half_extents) {}

void BoxCollisionObject::setPose(const Isometry3& T_base_box, double margin) {
  t = T_base_box;
  const Eigen::Vector3d e = T_base_box.linear().cwiseAbs() * half_ + Eigen::Vector3d::Constant(margin);
  aabb.min_ = T_base_box.translation() - e;
  aabb.max_ = T_base_box.translation() + e;
}

PlacedGripper::PlacedGripper(const GripperCollisionModel& model) : model_(&model) {
  boxes_.reserve(model.numBoxes());
  for (std::size_t i = 0; i < model.numBoxes(); ++i) {
    boxes_.emplace_back(model.geometry(i), model.halfExtents(i));
    boxes_.back().setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(i)));
  }
  place(Isometry3::Identity(), model.gripper().widthMax());
}

void PlacedGripper::place(const Isometry3& T_base_grasp, double width, double margin) {
  if (!T_base_grasp.matrix().allFinite()) throw InputError("T_base_grasp", "pose is not finite");
  if (!std::isfinite(width)) throw InputError("width", "gripper width is not finite");
  T_base_grasp_ = T_base_grasp;
  width_ = width;
  for (std::size_t i = 0; i < boxes_.size(); ++i) {
    boxes_[i].setPose(T_base_grasp * model_->T_grasp_box(i, width), margin);
    if (i == 0) {
      aabb_ = boxes_[i].getAABB();
    } else {
      aabb_ += boxes_[i].getAABB();
    }
  }
}

}  // namespace unidiff
