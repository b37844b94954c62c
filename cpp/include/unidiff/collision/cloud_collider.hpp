#pragma once
// The gripper against the scene point cloud (table included), base frame.
//
// Representation: every point is an fcl::Sphered of radius
// CollisionConfig::point_radius (0 = an exact point), all sharing one
// geometry, in an FCL dynamic AABB tree built once per cloud. A query places
// the gripper's boxes, asks the tree for the points whose AABB overlaps each
// box's tight AABB, and decides each candidate with FCL's exact sphere-box
// test. Why not an octomap OcTree: an octree replaces each point by the grid
// cell that contains it, so the answer depends on where the grid happens to
// fall (up to one cell, 4 mm at the usual resolution, of false contact),
// and it counts cells, not points, so a "few noisy points" tolerance cannot
// be stated. The sphere tree is exact, counts distinct points, and is as
// fast: on a 50k-point table + cylinder scene (test
// CloudCollider.SpeedOn50kPoints, 2-core machine, Release) a strict query
// takes about 11 us (7 us for a free pose), the build about 40 ms; an FCL
// OcTree of the same cloud at 4 mm took 11-23 us per query on the same kind
// of poses. Counting every point inside (no early stop) costs more, about
// 0.3 ms per pose when the gripper is buried in the table.
//
// Queries are const and thread-safe (the tree is only read); give each thread
// its own PlacedGripper when using the workspace overloads.
#include <Eigen/Core>
#include <fcl/fcl.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <cstddef>
#include <limits>
#include <memory>
#include <vector>

#include "unidiff/collision/collision_config.hpp"
#include "unidiff/collision/gripper_collision_model.hpp"

namespace unidiff {

class CloudCollider {
 public:
  /// `points_base`: N x 3, one point per row, metres, base frame. Rows with a
  /// non-finite coordinate (invalid depth) are skipped. N = 0 is allowed (an
  /// empty scene collides with nothing). Throws InputError on a bad config.
  CloudCollider(const GripperCollisionModel& gripper, const Eigen::Ref<const Eigen::MatrixX3d>& points_base,
                const CollisionConfig& config = {});
  /// The same from a PCL cloud (base frame, metres); NaN points are skipped.
  CloudCollider(const GripperCollisionModel& gripper, const pcl::PointCloud<pcl::PointXYZ>& cloud_base,
                const CollisionConfig& config = {});

  CloudCollider(const CloudCollider&) = delete;
  CloudCollider& operator=(const CloudCollider&) = delete;

  /// True when more than config.allowed_points scene points are inside the
  /// gripper with its grasp frame at `T_base_grasp` and the pads `width` m
  /// apart (use the open width for "collision-free" in the result's sense).
  bool collides(const Isometry3& T_base_grasp, double width) const;
  /// The same for an already placed gripper (workspace; no allocation).
  bool collides(const PlacedGripper& placed) const;
  /// Whether the open gripper (`width`) collides anywhere on its straight
  /// approach: at T_base_grasp and backed off along its -z by `step`,
  /// 2 `step`, ... up to `distance` (the pre-grasp; step <= 0 checks the
  /// grasp alone). A grasp whose own pose is free but whose pad passes
  /// through a mug's rim on the way down pushes the mug over before closing.
  bool collidesOnApproach(const Isometry3& T_base_grasp, double width, double distance, double step) const;

  /// Number of distinct scene points inside (or, with a radius, touching) the
  /// gripper; counting stops once it exceeds `stop_after`.
  std::size_t countPointsInside(const Isometry3& T_base_grasp, double width,
                                std::size_t stop_after = std::numeric_limits<std::size_t>::max()) const;
  std::size_t countPointsInside(const PlacedGripper& placed,
                                std::size_t stop_after = std::numeric_limits<std::size_t>::max()) const;

  /// Points kept (finite ones).
  std::size_t numPoints() const { return points_.size(); }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  const GripperCollisionModel& model() const { return model_; }
  const CollisionConfig& config() const { return config_; }

 private:
  void build();

  GripperCollisionModel model_;
  CollisionConfig config_;
  std::vector<Eigen::Vector3d> points_;
  std::shared_ptr<fcl::Sphered> sphere_;
  std::vector<fcl::CollisionObjectd> objects_;  ///< one per point, userData = the point index
  std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd> tree_;
};

}  // namespace unidiff
