#include "unidiff/collision/cloud_collider.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace unidiff {
namespace {

std::size_t indexOf(const fcl::CollisionObjectd* o) {
  return static_cast<std::size_t>(reinterpret_cast<std::uintptr_t>(o->getUserData()));
}

/// State of one box's broadphase query.
struct BoxQuery {
  const fcl::CollisionObjectd* box = nullptr;
  const std::vector<std::size_t>* earlier = nullptr;  ///< sorted points already counted by earlier boxes
  std::vector<std::size_t>* hits = nullptr;           ///< points found by this box (null when not needed)
  std::size_t count = 0;                              ///< distinct points so far, all boxes
  std::size_t stop_after = 0;                         ///< stop once count > stop_after
  fcl::CollisionRequestd request;                     ///< one contact, no contact data: a yes/no test
};

// Called by the tree for every point whose AABB overlaps the box's AABB;
// decides it with FCL's exact sphere-box test. Returns true to stop.
bool onCandidate(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto* q = static_cast<BoxQuery*>(data);
  const fcl::CollisionObjectd* point = o1 == q->box ? o2 : o1;
  const std::size_t idx = indexOf(point);
  if (q->earlier != nullptr && std::binary_search(q->earlier->begin(), q->earlier->end(), idx)) return false;
  fcl::CollisionResultd result;
  if (fcl::collide(o1, o2, q->request, result) == 0) return false;
  ++q->count;
  if (q->hits != nullptr) q->hits->push_back(idx);
  return q->count > q->stop_after;
}

}  // namespace

CloudCollider::CloudCollider(const GripperCollisionModel& gripper,
                             const Eigen::Ref<const Eigen::MatrixX3d>& points_base, const CollisionConfig& config)
    : model_(gripper), config_(config) {
  config_.validate();
  points_.reserve(static_cast<std::size_t>(points_base.rows()));
  for (Eigen::Index r = 0; r < points_base.rows(); ++r) {
    const Eigen::Vector3d p = points_base.row(r).transpose();
    if (p.allFinite()) points_.push_back(p);
  }
  build();
}

CloudCollider::CloudCollider(const GripperCollisionModel& gripper, const pcl::PointCloud<pcl::PointXYZ>& cloud_base,
                             const CollisionConfig& config)
    : model_(gripper), config_(config) {
  config_.validate();
  points_.reserve(cloud_base.size());
  for (const pcl::PointXYZ& q : cloud_base.points) {
    const Eigen::Vector3d p(q.x, q.y, q.z);
    if (p.allFinite()) points_.push_back(p);
  }
  build();
}

void CloudCollider::build() {
  sphere_ = std::make_shared<fcl::Sphered>(config_.point_radius);
  sphere_->computeLocalAABB();
  objects_.reserve(points_.size());
  std::vector<fcl::CollisionObjectd*> registered;
  registered.reserve(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    fcl::Transform3d tf = fcl::Transform3d::Identity();
    tf.translation() = points_[i];
    objects_.emplace_back(sphere_, tf);  // an identity rotation gives the exact AABB p +- r
    objects_.back().setUserData(reinterpret_cast<void*>(static_cast<std::uintptr_t>(i)));
    registered.push_back(&objects_.back());
  }
  tree_ = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
  if (!registered.empty()) tree_->registerObjects(registered);
  tree_->setup();
}

bool CloudCollider::collides(const Isometry3& T_base_grasp, double width) const {
  PlacedGripper placed(model_);
  placed.place(T_base_grasp, width);
  return collides(placed);
}

bool CloudCollider::collides(const PlacedGripper& placed) const {
  const auto allowed = static_cast<std::size_t>(config_.allowed_points);
  return countPointsInside(placed, allowed) > allowed;
}

bool CloudCollider::collidesOnApproach(const Isometry3& T_base_grasp, double width, double distance,
                                       double step) const {
  PlacedGripper placed(model_);
  const int steps = step > 0 ? static_cast<int>(std::ceil(distance / step - 1e-9)) : 0;
  for (int k = 0; k <= steps; ++k) {
    const double back = std::min(distance, k * step);
    placed.place(T_base_grasp * Isometry3(Eigen::Translation3d(0, 0, -back)), width);
    if (collides(placed)) return true;
  }
  return false;
}

std::size_t CloudCollider::countPointsInside(const Isometry3& T_base_grasp, double width,
                                             std::size_t stop_after) const {
  PlacedGripper placed(model_);
  placed.place(T_base_grasp, width);
  return countPointsInside(placed, stop_after);
}

std::size_t CloudCollider::countPointsInside(const PlacedGripper& placed, std::size_t stop_after) const {
  if (points_.empty()) return 0;
  // A point inside two boxes (they touch along the fingers) counts once: each
  // box skips the points earlier boxes found. A strict query stops at the
  // first point and needs no lists.
  const bool track = stop_after > 0;
  std::vector<std::size_t> earlier, hits;
  BoxQuery q;
  q.stop_after = stop_after;
  for (std::size_t i = 0; i < placed.numBoxes(); ++i) {
    // The manager's collide() takes a non-const object but only reads it.
    auto* box = const_cast<BoxCollisionObject*>(&placed.box(i));
    q.box = box;
    q.earlier = track && !earlier.empty() ? &earlier : nullptr;
    q.hits = track ? &hits : nullptr;
    hits.clear();
    tree_->collide(box, &q, onCandidate);
    if (q.count > stop_after) return q.count;
    if (track && !hits.empty()) {
      const auto mid = static_cast<std::ptrdiff_t>(earlier.size());
      earlier.insert(earlier.end(), hits.begin(), hits.end());
      std::sort(earlier.begin() + mid, earlier.end());
      std::inplace_merge(earlier.begin(), earlier.begin() + mid, earlier.end());
    }
  }
  return q.count;
}

}  // namespace unidiff
