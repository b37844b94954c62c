#pragma once
// The gripper against a triangle mesh (an object's ground-truth mesh, for the
// collision-free rate): fcl::BVHModel<OBBRSS> of the triangles, the gripper's
// boxes tested against it with FCL's exact box-triangle narrowphase.
//
// A surface test alone misses a box buried entirely inside a solid, so when
// the mesh is closed (every edge, with vertices welded by position, shared by
// an even number of triangles) a box that touches no triangle but whose
// centre is inside the mesh (ray-parity, majority of three rays) collides as
// well. An open mesh is treated as a surface only.
#include <Eigen/Core>
#include <fcl/fcl.h>

#include <memory>
#include <vector>

#include "unidiff/collision/gripper_collision_model.hpp"

namespace unidiff {

class MeshCollider {
 public:
  /// `vertices`: N x 3 (m, mesh frame); `triangles`: M x 3 vertex indices.
  /// `T_base_mesh`: the mesh's pose in the base frame. M = 0 is allowed (an
  /// empty mesh collides with nothing). Throws InputError naming `vertices` or
  /// `triangles` on a non-finite vertex or an index out of range.
  MeshCollider(const GripperCollisionModel& gripper, const Eigen::Ref<const Eigen::MatrixX3d>& vertices,
               const Eigen::Ref<const Eigen::MatrixX3i>& triangles,
               const Isometry3& T_base_mesh = Isometry3::Identity());

  MeshCollider(const MeshCollider&) = delete;
  MeshCollider& operator=(const MeshCollider&) = delete;

  /// True when the gripper (grasp frame at `T_base_grasp`, pads `width` m
  /// apart) touches or penetrates the mesh.
  bool collides(const Isometry3& T_base_grasp, double width) const;
  /// The same for an already placed gripper (workspace).
  bool collides(const PlacedGripper& placed) const;

  /// Whether the mesh is closed, so that the inside test applies.
  bool isClosed() const { return closed_; }
  /// Whether `p_base` (base frame) lies inside the closed mesh (false for an open one).
  bool contains(const Eigen::Vector3d& p_base) const;
  std::size_t numTriangles() const { return tris_.size(); }
  const GripperCollisionModel& model() const { return model_; }
  const Isometry3& T_base_mesh() const { return T_base_mesh_; }

 private:
  struct Triangle {
    Eigen::Vector3d v0, e1, e2;  ///< first vertex and the two edges from it, mesh frame
  };
  int rayCrossings(const Eigen::Vector3d& origin_mesh, const Eigen::Vector3d& dir) const;

  GripperCollisionModel model_;
  Isometry3 T_base_mesh_;
  std::vector<Triangle> tris_;
  bool closed_ = false;
  Eigen::AlignedBox3d box_mesh_;  ///< bounds of the vertices, mesh frame
  std::shared_ptr<fcl::BVHModel<fcl::OBBRSSd>> bvh_;
  std::unique_ptr<fcl::CollisionObjectd> object_;
};

}  // namespace unidiff
