#include "unidiff/sim/scene_bodies.hpp"

#include <Eigen/Eigenvalues>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>

#include "unidiff/common/error.hpp"
#include "unidiff/sim/bullet_conversions.hpp"
#include "unidiff/sim/convex_decomposition.hpp"

namespace unidiff {

namespace {

/// The zeroth, first and second moments of a mesh's faces, each face standing for an element (a tetrahedron, a sheet).
struct FaceMoments {
  double zeroth = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
};

/// Sums over the faces (a, b, c) of w, w s / d1 and w / d2 (aa' + bb' + cc' + s s'), s = a + b + c, w = weight(a, b, c).
template <class Weight>
FaceMoments faceMoments(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles, double d1, double d2,
                        Weight weight) {
  FaceMoments m;
  for (Eigen::Index f = 0; f < triangles.rows(); ++f) {
    const Eigen::Vector3d a = vertices.row(triangles(f, 0)).transpose();
    const Eigen::Vector3d b = vertices.row(triangles(f, 1)).transpose();
    const Eigen::Vector3d c = vertices.row(triangles(f, 2)).transpose();
    const double w = weight(a, b, c);
    const Eigen::Vector3d s = a + b + c;
    m.zeroth += w;
    m.first += w * s / d1;
    m.second += w / d2 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  return m;
}

/// Volume, centroid and central inertia (unit density) of a body whose moments are `scale` times `m`.
MeshMassProperties massProperties(const FaceMoments& m, double scale) {
  MeshMassProperties out;
  out.volume = scale * m.zeroth;
  out.centroid = m.first / m.zeroth;
  const Eigen::Matrix3d central = scale * (m.second - m.zeroth * out.centroid * out.centroid.transpose());
  out.inertia = central.trace() * Eigen::Matrix3d::Identity() - central;
  return out;
}

}  // namespace

MeshMassProperties meshMassProperties(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles,
                                      const std::string& input) {
  // Each face and the origin span a signed tetrahedron; for one with vertices
  // 0, a, b, c and volume v: integral of x = v s / 4, of x x^T = v/20 (aa' + bb' + cc' + s s').
  const FaceMoments m = faceMoments(vertices, triangles, 4, 20,
                                    [](const auto& a, const auto& b, const auto& c) { return a.dot(b.cross(c)) / 6; });
  if (!(m.zeroth > 0)) throw InputError(input, "mesh encloses no volume (open or inside-out)");
  return massProperties(m, 1.0);
}

MeshMassProperties shellMassProperties(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles,
                                       double wall, const std::string& input) {
  // A uniform triangle of area A: integral of x = A s / 3, of x x^T = A/12 (aa' + bb' + cc' + s s').
  const FaceMoments m = faceMoments(vertices, triangles, 3, 12, [](const auto& a, const auto& b, const auto& c) {
    return (b - a).cross(c - a).norm() / 2;
  });
  if (!(m.zeroth > 0 && wall > 0)) throw InputError(input, "shell has no area or no wall thickness");
  return massProperties(m, wall);
}

SceneBodies::SceneBodies(SimWorld& world, const SceneTruth& scene, double object_friction) : world_(world) {
  const SimConfig& cfg = world.config();
  // The table and a stand: Bullet multiplies the two bodies' coefficients, so
  // these give each object on them the stated friction and rolling friction.
  const auto asSurface = [&](btRigidBody::btRigidBodyConstructionInfo& info) {
    info.m_friction = toBt(cfg.table_object_friction / object_friction);
    info.m_rollingFriction = toBt(cfg.table_rolling_friction / object_friction);
  };
  const TableTruth& t = scene.table;
  auto table_shape = std::make_unique<btBoxShape>(toBt(Eigen::Vector3d(t.size_xy.x() / 2, t.size_xy.y() / 2, t.thickness / 2)));
  btRigidBody::btRigidBodyConstructionInfo table_info(0, nullptr, table_shape.get());
  table_info.m_startWorldTransform.setOrigin(toBt(Eigen::Vector3d(t.centre_xy.x(), t.centre_xy.y(), t.top_z - t.thickness / 2)));
  asSurface(table_info);
  bodies_.push_back(std::make_unique<btRigidBody>(table_info));
  shapes_.push_back(std::move(table_shape));

  for (const ObjectTruth& o : scene.objects) {
    const std::string input = o.mesh_file.string();
    const MeshMassProperties mp = o.shell ? shellMassProperties(o.mesh.vertices, o.mesh.triangles, o.shell->wall, input)
                                          : meshMassProperties(o.mesh.vertices, o.mesh.triangles, input);
    const double density = o.shell ? o.shell->density : cfg.object_density;
    // The body frame: centroid and principal axes (Bullet wants a diagonal inertia).
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(mp.inertia);
    Eigen::Matrix3d axes = eig.eigenvectors();
    if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
    Isometry3 T_world_com = Isometry3::Identity();
    T_world_com.linear() = axes;
    T_world_com.translation() = mp.centroid;
    const Isometry3 T_com_mesh = T_world_com.inverse();  // the mesh is given in the world (base) frame

    auto compound = std::make_unique<btCompoundShape>();
    const std::vector<ConvexPiece> pieces = decomposeConvex(o.mesh.vertices, o.mesh.triangles, cfg.decomposition, input);
    for (const ConvexPiece& piece : pieces) {
      auto hull = std::make_unique<btConvexHullShape>();
      for (const Eigen::Vector3d& p : piece) hull->addPoint(toBt(Eigen::Vector3d(T_com_mesh * p)), false);
      hull->recalcLocalAabb();
      hull->setMargin(toBt(cfg.decomposition.hull_margin));
      compound->addChildShape(btTransform::getIdentity(), hull.get());
      shapes_.push_back(std::move(hull));
    }
    // A support (the target's stand) is fixed to the table like furniture: mass 0 makes it static.
    const bool fixed = o.role == "support";
    const double mass = fixed ? 0.0 : density * mp.volume;
    const Eigen::Vector3d inertia = fixed ? Eigen::Vector3d::Zero() : Eigen::Vector3d((density * eig.eigenvalues()).cwiseMax(1e-12));
    btRigidBody::btRigidBodyConstructionInfo info(toBt(mass), nullptr, compound.get(), toBt(inertia));
    info.m_startWorldTransform = toBt(T_world_com);
    info.m_friction = toBt(object_friction);
    info.m_spinningFriction = toBt(cfg.object_spinning_friction);
    if (fixed) asSurface(info);
    auto body = std::make_unique<btRigidBody>(info);
    // Sleeping would freeze a resting object at the start of a grasp.
    body->setActivationState(DISABLE_DEACTIVATION);
    objects_.push_back(Object{body.get(), T_com_mesh, mass, pieces.size()});
    bodies_.push_back(std::move(body));
    shapes_.push_back(std::move(compound));
  }
  for (const auto& b : bodies_) world.dynamics().addRigidBody(b.get());
}

SceneBodies::~SceneBodies() {
  for (const auto& b : bodies_) world_.dynamics().removeRigidBody(b.get());
}

const btCollisionObject* SceneBodies::table() const { return bodies_.front().get(); }

Isometry3 SceneBodies::T_world_mesh(std::size_t i) const {
  return toEigen(objects_[i].body->getWorldTransform()) * objects_[i].T_com_mesh;
}

}  // namespace unidiff
