#include "unidiff/collision/mesh_collider.hpp"

#include <array>
#include <cstdint>
#include <map>
#include <unordered_map>

#include "unidiff/common/error.hpp"

namespace unidiff {
namespace {

/// Vertex ids after welding vertices that have exactly the same position
/// (meshes written per face repeat their vertices).
std::vector<int> weldedIds(const Eigen::Ref<const Eigen::MatrixX3d>& v) {
  std::map<std::array<double, 3>, int> first;
  std::vector<int> id(static_cast<std::size_t>(v.rows()));
  for (Eigen::Index r = 0; r < v.rows(); ++r) {
    const std::array<double, 3> key{v(r, 0), v(r, 1), v(r, 2)};
    id[static_cast<std::size_t>(r)] = first.emplace(key, static_cast<int>(first.size())).first->second;
  }
  return id;
}

/// Closed = every edge (welded, non-degenerate) is shared by an even number of triangles.
bool isClosedMesh(const std::vector<int>& id, const Eigen::Ref<const Eigen::MatrixX3i>& tri) {
  if (tri.rows() == 0) return false;
  std::unordered_map<std::uint64_t, int> uses;
  uses.reserve(static_cast<std::size_t>(tri.rows()) * 3);
  for (Eigen::Index r = 0; r < tri.rows(); ++r) {
    for (int k = 0; k < 3; ++k) {
      auto a = static_cast<std::uint32_t>(id[static_cast<std::size_t>(tri(r, k))]);
      auto b = static_cast<std::uint32_t>(id[static_cast<std::size_t>(tri(r, (k + 1) % 3))]);
      if (a == b) continue;
      if (a > b) std::swap(a, b);
      ++uses[(static_cast<std::uint64_t>(a) << 32) | b];
    }
  }
  for (const auto& [edge, n] : uses) {
    if (n % 2 != 0) return false;
  }
  return !uses.empty();
}

}  // namespace

MeshCollider::MeshCollider(const GripperCollisionModel& gripper, const Eigen::Ref<const Eigen::MatrixX3d>& vertices,
                           const Eigen::Ref<const Eigen::MatrixX3i>& triangles, const Isometry3& T_base_mesh)
    : model_(gripper), T_base_mesh_(T_base_mesh) {
  if (!T_base_mesh.matrix().allFinite()) throw InputError("T_base_mesh", "pose is not finite");
  if (!vertices.allFinite()) throw InputError("vertices", "a mesh vertex is not finite");
  const Eigen::Index n = vertices.rows();
  for (Eigen::Index r = 0; r < triangles.rows(); ++r) {
    for (int k = 0; k < 3; ++k) {
      if (triangles(r, k) < 0 || triangles(r, k) >= n)
        throw InputError("triangles", "triangle " + std::to_string(r) + " refers to vertex " +
                                          std::to_string(triangles(r, k)) + " of " + std::to_string(n));
    }
  }
  if (triangles.rows() == 0) return;

  std::vector<Eigen::Vector3d> pts(static_cast<std::size_t>(n));
  for (Eigen::Index r = 0; r < n; ++r) {
    pts[static_cast<std::size_t>(r)] = vertices.row(r).transpose();
    box_mesh_.extend(pts[static_cast<std::size_t>(r)]);
  }
  std::vector<fcl::Triangle> fcl_tris;
  fcl_tris.reserve(static_cast<std::size_t>(triangles.rows()));
  tris_.reserve(static_cast<std::size_t>(triangles.rows()));
  for (Eigen::Index r = 0; r < triangles.rows(); ++r) {
    const auto a = static_cast<std::size_t>(triangles(r, 0));
    const auto b = static_cast<std::size_t>(triangles(r, 1));
    const auto c = static_cast<std::size_t>(triangles(r, 2));
    fcl_tris.emplace_back(a, b, c);
    tris_.push_back({pts[a], pts[b] - pts[a], pts[c] - pts[a]});
  }
  closed_ = isClosedMesh(weldedIds(vertices), triangles);

  bvh_ = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  bvh_->beginModel(static_cast<int>(fcl_tris.size()), static_cast<int>(pts.size()));
  bvh_->addSubModel(pts, fcl_tris);
  bvh_->endModel();
  bvh_->computeLocalAABB();
  object_ = std::make_unique<fcl::CollisionObjectd>(bvh_, T_base_mesh_);
}

bool MeshCollider::collides(const Isometry3& T_base_grasp, double width) const {
  PlacedGripper placed(model_);
  placed.place(T_base_grasp, width);
  return collides(placed);
}

bool MeshCollider::collides(const PlacedGripper& placed) const {
  if (!object_) return false;
  const fcl::AABBd& mesh_aabb = object_->getAABB();
  fcl::CollisionRequestd request;  // one contact, no contact data: a yes/no test
  for (std::size_t i = 0; i < placed.numBoxes(); ++i) {
    const BoxCollisionObject& box = placed.box(i);
    if (!box.getAABB().overlap(mesh_aabb)) continue;
    fcl::CollisionResultd result;
    if (fcl::collide(&box, object_.get(), request, result) > 0) return true;
  }
  if (closed_) {
    // No box crosses the surface: each is wholly inside or wholly outside.
    for (std::size_t i = 0; i < placed.numBoxes(); ++i) {
      if (placed.box(i).getAABB().overlap(mesh_aabb) && contains(placed.box(i).getTranslation())) return true;
    }
  }
  return false;
}

bool MeshCollider::contains(const Eigen::Vector3d& p_base) const {
  if (!closed_) return false;
  const Eigen::Vector3d p = T_base_mesh_.inverse() * p_base;
  if (!box_mesh_.contains(p)) return false;
  // Three generic directions; a ray through an edge or a vertex can miscount,
  // the majority cannot unless two of three do.
  static const std::array<Eigen::Vector3d, 3> dirs = {
      Eigen::Vector3d(0.5773, 0.5814, 0.5735).normalized(),
      Eigen::Vector3d(-0.7071, 0.0123, 0.7070).normalized(),
      Eigen::Vector3d(0.1049, -0.9903, -0.0912).normalized()};
  int odd = 0;
  for (const Eigen::Vector3d& d : dirs) odd += rayCrossings(p, d) % 2;
  return odd >= 2;
}

int MeshCollider::rayCrossings(const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  // Moller-Trumbore, counting hits at t > 0.
  int n = 0;
  for (const Triangle& t : tris_) {
    const Eigen::Vector3d h = d.cross(t.e2);
    const double a = t.e1.dot(h);
    if (std::abs(a) < 1e-18) continue;
    const double f = 1.0 / a;
    const Eigen::Vector3d s = o - t.v0;
    const double u = f * s.dot(h);
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d qv = s.cross(t.e1);
    const double v = f * d.dot(qv);
    if (v < 0.0 || u + v > 1.0) continue;
    if (f * t.e2.dot(qv) > 0.0) ++n;
  }
  return n;
}

}  // namespace unidiff
