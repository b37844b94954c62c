#pragma once
// The scene of a SceneTruth in the Bullet world: the table as a static box,
// every object as a rigid body whose shape is the compound of its mesh's
// convex pieces (HACD): dynamic with mass = density x enclosed volume and the
// inertia of the solid mesh, except a "support" (a stand the target rests
// on), which is static and has the table's friction.
#include <memory>
#include <vector>

#include "unidiff/common/transform.hpp"
#include "unidiff/sim/scene_truth.hpp"
#include "unidiff/sim/sim_world.hpp"

class btRigidBody;
class btCollisionShape;

namespace unidiff {

/// Mass properties of a closed triangle mesh of unit density.
struct MeshMassProperties {
  double volume = 0;                                   ///< enclosed volume (m^3)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< centre of the enclosed volume
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();   ///< about the centroid, per unit density (m^5)
};
/// Exact for a closed mesh with outward (counter-clockwise) faces, by
/// signed tetrahedra from the origin. Throws InputError naming `input` when
/// the enclosed volume is not positive (an open or inside-out mesh).
MeshMassProperties meshMassProperties(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles,
                                      const std::string& input);

/// The same for a thin shell of thickness `wall` (m) over the mesh's
/// surface (a hollow vessel meshed closed): `volume` is the wall's (area x
/// wall), `centroid` and `inertia` the wall's, exact in the thin-wall limit
/// (each face a uniform triangular sheet). Open meshes are fine. Throws
/// InputError naming `input` when the surface has no area.
MeshMassProperties shellMassProperties(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles,
                                       double wall, const std::string& input);

class SceneBodies {
 public:
  struct Object {
    btRigidBody* body = nullptr;
    Isometry3 T_com_mesh = Isometry3::Identity();  ///< the mesh frame (base at the start) in the body frame
    double mass = 0;                                ///< kg
    std::size_t pieces = 0;                         ///< convex hulls of its shape
  };

  /// Adds the table and the objects of `scene` to `world`. `object_friction`
  /// is the objects' coefficient against the fingers (the robot's is 1).
  SceneBodies(SimWorld& world, const SceneTruth& scene, double object_friction);
  /// Removes them from the world.
  ~SceneBodies();
  SceneBodies(const SceneBodies&) = delete;
  SceneBodies& operator=(const SceneBodies&) = delete;

  const btCollisionObject* table() const;
  /// Same order as SceneTruth::objects.
  const std::vector<Object>& objects() const { return objects_; }
  /// Where object `i`'s mesh is now: maps its gt.json vertices to their current place.
  Isometry3 T_world_mesh(std::size_t i) const;

 private:
  SimWorld& world_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btRigidBody>> bodies_;  ///< [0] the table, then the objects
  std::vector<Object> objects_;
};

}  // namespace unidiff
