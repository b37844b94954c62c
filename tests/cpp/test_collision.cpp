#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <random>
#include <thread>
#include <vector>

#include "unidiff/collision/arm_collider.hpp"
#include "unidiff/collision/cloud_collider.hpp"
#include "unidiff/collision/collision_config.hpp"
#include "unidiff/collision/gripper_collision_model.hpp"
#include "unidiff/collision/gripper_pair.hpp"
#include "unidiff/collision/mesh_collider.hpp"
#include "unidiff/collision/occlusion_shadow.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/robot/gripper.hpp"
#include "unidiff/robot/kinematics.hpp"
#include "unidiff/robot/robot_model.hpp"
#include "unidiff/selection/single_arm.hpp"

using namespace unidiff;

namespace {

constexpr double kPi = 3.14159265358979323846;

const GripperCollisionModel& model() {
  static const GripperCollisionModel m(GripperModel::loadDefault());
  return m;
}
double openWidth() { return model().gripper().widthMax(); }  // 0.0577 m

Isometry3 pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}
Isometry3 translation(double x, double y, double z) { return pose(Eigen::Matrix3d::Identity(), {x, y, z}); }
Eigen::Matrix3d rot(double angle, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

struct Mesh {
  Eigen::MatrixX3d v;
  Eigen::MatrixX3i f;
};

/// A closed box mesh (8 vertices, 12 outward triangles) of full edge lengths
/// `size` centred at `T` (its axes = T's).
Mesh boxMesh(const Isometry3& T, const Eigen::Vector3d& size) {
  Mesh m;
  m.v.resize(8, 3);
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d c((i & 1 ? 0.5 : -0.5) * size.x(), (i & 2 ? 0.5 : -0.5) * size.y(),
                            (i & 4 ? 0.5 : -0.5) * size.z());
    m.v.row(i) = (T * c).transpose();
  }
  m.f.resize(12, 3);
  m.f << 0, 2, 1, 1, 2, 3,  // z-
      4, 5, 6, 5, 7, 6,     // z+
      0, 1, 4, 1, 5, 4,     // y-
      2, 6, 3, 3, 6, 7,     // y+
      0, 4, 2, 2, 4, 6,     // x-
      1, 3, 5, 3, 7, 5;     // x+
  return m;
}

/// The same box with every triangle carrying its own three vertices (as a
/// mesh written per face is): closed once vertices are welded by position.
Mesh unweld(const Mesh& m) {
  Mesh u;
  u.v.resize(m.f.rows() * 3, 3);
  u.f.resize(m.f.rows(), 3);
  for (Eigen::Index r = 0; r < m.f.rows(); ++r) {
    for (int k = 0; k < 3; ++k) {
      u.v.row(3 * r + k) = m.v.row(m.f(r, k));
      u.f(r, k) = static_cast<int>(3 * r + k);
    }
  }
  return u;
}

/// Points on the surface of a box (size, pose T) on a grid of `spacing` m.
Eigen::MatrixX3d boxSurfaceCloud(const Isometry3& T, const Eigen::Vector3d& size, double spacing) {
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector3d h = size / 2;
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const int na = static_cast<int>(std::ceil(size[a] / spacing)), nb = static_cast<int>(std::ceil(size[b] / spacing));
    for (double s : {-1.0, 1.0}) {
      for (int i = 0; i <= na; ++i) {
        for (int j = 0; j <= nb; ++j) {
          Eigen::Vector3d p;
          p[axis] = s * h[axis];
          p[a] = -h[a] + size[a] * i / na;
          p[b] = -h[b] + size[b] * j / nb;
          pts.push_back(T * p);
        }
      }
    }
  }
  Eigen::MatrixX3d m(pts.size(), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) m.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  return m;
}

/// Brute force: distinct points within `radius` of (or inside) any gripper box.
std::size_t bruteForceCount(const Eigen::MatrixX3d& pts, const Isometry3& T_base_grasp, double width, double radius) {
  std::vector<Isometry3> T_box_base;
  for (std::size_t i = 0; i < model().numBoxes(); ++i)
    T_box_base.push_back((T_base_grasp * model().T_grasp_box(i, width)).inverse());
  std::size_t n = 0;
  for (Eigen::Index r = 0; r < pts.rows(); ++r) {
    const Eigen::Vector3d p = pts.row(r).transpose();
    for (std::size_t i = 0; i < model().numBoxes(); ++i) {
      const Eigen::Vector3d q = T_box_base[i] * p;
      const Eigen::Vector3d outside = (q.cwiseAbs() - model().halfExtents(i)).cwiseMax(0.0);
      if (outside.squaredNorm() <= radius * radius) {
        ++n;
        break;
      }
    }
  }
  return n;
}

/// Singular and generic poses of the whole set-up (gripper and scene moved together).
std::vector<Isometry3> scenePoses() {
  return {Isometry3::Identity(),
          pose(rot(kPi, Eigen::Vector3d::UnitZ()), Eigen::Vector3d::Zero()),
          pose(rot(kPi, Eigen::Vector3d::UnitX()), {0.1, -0.2, 0.3}),
          pose(rot(kPi, Eigen::Vector3d(1, 1, 0)), {0.5, 0.0, -0.1}),
          pose(rot(1e-5, Eigen::Vector3d(0, 1, 1)), {0.0, 0.0, 1e-6}),
          pose(rot(0.7, Eigen::Vector3d(0.3, -0.5, 0.8)), {0.62, 0.31, -0.05})};
}

// The thin box between the pads: 2 cm along y, centred at the grasp centre.
const Eigen::Vector3d kThinSize(0.03, 0.02, 0.03);
Isometry3 thinBoxInGrasp() { return translation(0.0, 0.0, -0.0185); }

}  // namespace

// ---- the gripper model ------------------------------------------------------

TEST(GripperCollisionModel, BoxesFollowTheGripperModel) {
  const GripperCollisionModel& m = model();
  ASSERT_EQ(m.numBoxes(), 7u);
  PlacedGripper placed(m);
  const Isometry3 T = pose(rot(0.4, Eigen::Vector3d(1, 2, 3)), {0.1, 0.2, 0.3});
  placed.place(T, 0.03);
  for (std::size_t i = 0; i < m.numBoxes(); ++i) {
    const Isometry3 expected = T * m.gripper().T_grasp_box(m.gripper().boxes()[i], 0.03);
    EXPECT_TRUE(placed.box(i).getTransform().isApprox(expected, 1e-12)) << m.boxName(i);
    EXPECT_TRUE(m.geometry(i)->side.isApprox(m.gripper().boxes()[i].size));
    // The tight AABB holds every corner of the rotated box and touches the extreme one.
    const fcl::AABBd& aabb = placed.box(i).getAABB();
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d s((c & 1) ? 1 : -1, (c & 2) ? 1 : -1, (c & 4) ? 1 : -1);
      const Eigen::Vector3d p = expected * s.cwiseProduct(m.halfExtents(i));
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    EXPECT_TRUE(aabb.min_.isApprox(lo, 1e-12));
    EXPECT_TRUE(aabb.max_.isApprox(hi, 1e-12));
  }
}

TEST(GripperCollisionModel, NonFiniteInputsAreErrors) {
  PlacedGripper placed(model());
  Isometry3 bad = Isometry3::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_THROW(placed.place(bad, 0.03), InputError);
  EXPECT_THROW(placed.place(Isometry3::Identity(), std::nan("")), InputError);
  CollisionConfig c;
  c.point_radius = -0.001;
  EXPECT_THROW(c.validate(), InputError);
  c = {};
  c.allowed_points = -1;
  EXPECT_THROW(CloudCollider(model(), Eigen::MatrixX3d(0, 3), c), InputError);
}

// ---- thin box between the pads: mesh and cloud --------------------------------

TEST(MeshCollider, GripperStraddlingThinBoxIsFreeAndFingerThroughItCollides) {
  for (const Isometry3& W : scenePoses()) {
    const Isometry3 T_base_grasp = W;
    const Mesh box = boxMesh(T_base_grasp * thinBoxInGrasp(), kThinSize);
    const MeshCollider mesh(model(), box.v, box.f);
    EXPECT_TRUE(mesh.isClosed());
    EXPECT_FALSE(mesh.collides(T_base_grasp, openWidth()));
    // Shifted 2 cm along y, the -y pad's inner face is at y = -0.0089 in the box: through it.
    EXPECT_TRUE(mesh.collides(T_base_grasp * translation(0.0, 0.02, 0.0), openWidth()));
    EXPECT_TRUE(mesh.collides(T_base_grasp * translation(0.0, -0.02, 0.0), openWidth()));
    // Closing the pads to 1.6 cm squeezes the 2 cm box.
    EXPECT_TRUE(mesh.collides(T_base_grasp, model().gripper().widthMin()));
  }
}

TEST(CloudCollider, GripperStraddlingThinBoxIsFreeAndFingerThroughItCollides) {
  for (const Isometry3& W : scenePoses()) {
    const Isometry3 T_base_grasp = W;
    const Eigen::MatrixX3d cloud = boxSurfaceCloud(T_base_grasp * thinBoxInGrasp(), kThinSize, 0.001);
    const CloudCollider collider(model(), cloud);
    EXPECT_EQ(collider.numPoints(), static_cast<std::size_t>(cloud.rows()));
    EXPECT_FALSE(collider.collides(T_base_grasp, openWidth()));
    EXPECT_EQ(collider.countPointsInside(T_base_grasp, openWidth()), 0u);
    const Isometry3 shifted = T_base_grasp * translation(0.0, 0.02, 0.0);
    EXPECT_TRUE(collider.collides(shifted, openWidth()));
    const std::size_t inside = collider.countPointsInside(shifted, openWidth());
    EXPECT_EQ(inside, bruteForceCount(cloud, shifted, openWidth(), 0.0));
    EXPECT_GT(inside, 100u);
  }
}

TEST(CloudCollider, AllowedPointsToleratesAFewNoisyPoints) {
  // One stray point on the +y pad, two on the -y pad, one in the palm.
  const Isometry3 T = pose(rot(0.3, Eigen::Vector3d(1, 0, 1)), {0.2, 0.1, 0.4});
  Eigen::MatrixX3d pts(4, 3);
  pts.row(0) = (T * Eigen::Vector3d(0.0, 0.031, -0.01)).transpose();
  pts.row(1) = (T * Eigen::Vector3d(0.01, -0.031, -0.02)).transpose();
  pts.row(2) = (T * Eigen::Vector3d(-0.01, -0.032, -0.03)).transpose();
  pts.row(3) = (T * Eigen::Vector3d(0.0, 0.0, -0.13)).transpose();
  for (int allowed = 0; allowed <= 5; ++allowed) {
    CollisionConfig c;
    c.allowed_points = allowed;
    const CloudCollider collider(model(), pts, c);
    EXPECT_EQ(collider.countPointsInside(T, openWidth()), 4u);
    EXPECT_EQ(collider.collides(T, openWidth()), allowed < 4) << allowed;
  }
  // Counting stops once past the limit.
  const CloudCollider strict(model(), pts);
  EXPECT_EQ(strict.countPointsInside(T, openWidth(), 1), 2u);
}

TEST(CloudCollider, PointOnTheBoundaryOfTwoBoxesCountsOnce) {
  // Pad and finger meet at z = -0.037; a 2 mm sphere centred on that plane touches both.
  Eigen::MatrixX3d pts(1, 3);
  pts.row(0) << 0.0, openWidth() / 2 + 0.003, -0.037;
  CollisionConfig c;
  c.point_radius = 0.002;
  c.allowed_points = 1;
  const CloudCollider collider(model(), pts, c);
  EXPECT_EQ(collider.countPointsInside(Isometry3::Identity(), openWidth()), 1u);
  EXPECT_FALSE(collider.collides(Isometry3::Identity(), openWidth()));  // one point, one allowed
  c.allowed_points = 0;
  const CloudCollider strict(model(), pts, c);
  EXPECT_TRUE(strict.collides(Isometry3::Identity(), openWidth()));
}

TEST(CloudCollider, ExactPointsInsideTheBoxesOnly) {
  Eigen::MatrixX3d pts(2, 3);
  pts.row(0) << 0.0, openWidth() / 2 + 0.003, -0.02;  // inside the +y pad
  pts.row(1) << 0.0, openWidth() / 2 - 1e-4, -0.02;   // 0.1 mm inside the pad gap
  const CloudCollider collider(model(), pts);
  EXPECT_EQ(collider.countPointsInside(Isometry3::Identity(), openWidth()), 1u);
  EXPECT_TRUE(collider.collides(Isometry3::Identity(), openWidth()));
}

// ---- a box in front of the fingertips; the palm driven into it ---------------

TEST(Collision, BoxInFrontOfTipsIsFreeAndPalmDrivenIntoItCollides) {
  // 3 x 4 x 6 cm, narrower (y) than the open pad gap, 1 cm in front of the tips.
  const Eigen::Vector3d size(0.03, 0.04, 0.06);
  for (const Isometry3& W : scenePoses()) {
    const Isometry3 T_base_box = W * translation(0.0, 0.0, 0.01 + size.z() / 2);
    const Mesh box = boxMesh(T_base_box, size);
    const MeshCollider mesh(model(), box.v, box.f);
    const Eigen::MatrixX3d cloud = boxSurfaceCloud(T_base_box, size, 0.002);
    const CloudCollider points(model(), cloud);
    // Approach along +z: free in front, free as the fingers straddle the box
    // (pad inner faces at +-2.885 cm, box at +-2 cm; palm front 2.7 mm short),
    // colliding once the palm front face (z = -0.1127) passes z = 0.01.
    for (double advance : {0.0, 0.05, 0.11}) {
      const Isometry3 T = W * translation(0.0, 0.0, advance);
      EXPECT_FALSE(mesh.collides(T, openWidth())) << advance;
      EXPECT_FALSE(points.collides(T, openWidth())) << advance;
    }
    const Isometry3 T_in = W * translation(0.0, 0.0, 0.15);
    EXPECT_TRUE(mesh.collides(T_in, openWidth()));
    EXPECT_TRUE(points.collides(T_in, openWidth()));
    // Only the palm: the points inside all lie in the palm's slab z in [-0.1527, -0.1127].
    const std::size_t n = points.countPointsInside(T_in, openWidth());
    EXPECT_EQ(n, bruteForceCount(cloud, T_in, openWidth(), 0.0));
    EXPECT_GT(n, 0u);
  }
}

// ---- solid meshes, open meshes, bad meshes -----------------------------------

TEST(MeshCollider, GripperBuriedInsideAClosedMeshCollides) {
  // A 1 m cube swallows the whole gripper without any box touching its faces.
  const Isometry3 T_base_grasp = pose(rot(0.5, Eigen::Vector3d(1, 1, 1)), {0.3, 0.0, 0.2});
  const Mesh cube = boxMesh(T_base_grasp * translation(0.0, 0.0, -0.15), Eigen::Vector3d::Constant(1.0));
  const MeshCollider solid(model(), cube.v, cube.f);
  ASSERT_TRUE(solid.isClosed());
  EXPECT_TRUE(solid.contains(T_base_grasp.translation()));
  EXPECT_TRUE(solid.collides(T_base_grasp, openWidth()));
  EXPECT_FALSE(solid.collides(T_base_grasp * translation(0.0, 0.0, 2.0), openWidth()));
  // Per-face vertices are welded: still closed.
  const Mesh loose = unweld(cube);
  const MeshCollider welded(model(), loose.v, loose.f);
  EXPECT_TRUE(welded.isClosed());
  EXPECT_TRUE(welded.collides(T_base_grasp, openWidth()));
  // Without its top face the mesh is an open surface: only surface contact counts.
  const Mesh open{cube.v, cube.f.topRows(10)};
  const MeshCollider surface(model(), open.v, open.f);
  EXPECT_FALSE(surface.isClosed());
  EXPECT_FALSE(surface.contains(T_base_grasp.translation()));
  EXPECT_FALSE(surface.collides(T_base_grasp, openWidth()));
}

TEST(MeshCollider, MeshPoseIsApplied) {
  // The thin box given in its own frame with its pose as T_base_mesh.
  const Isometry3 T_base_grasp = pose(rot(2.0, Eigen::Vector3d(0, 1, 0)), {-0.2, 0.4, 0.1});
  const Mesh box = boxMesh(Isometry3::Identity(), kThinSize);
  const MeshCollider mesh(model(), box.v, box.f, T_base_grasp * thinBoxInGrasp());
  EXPECT_FALSE(mesh.collides(T_base_grasp, openWidth()));
  EXPECT_TRUE(mesh.collides(T_base_grasp * translation(0.0, 0.02, 0.0), openWidth()));
  EXPECT_TRUE(mesh.contains(T_base_grasp * thinBoxInGrasp().translation()));
}

TEST(MeshCollider, EmptyAndBadMeshes) {
  const MeshCollider empty(model(), Eigen::MatrixX3d(0, 3), Eigen::MatrixX3i(0, 3));
  EXPECT_FALSE(empty.collides(Isometry3::Identity(), openWidth()));
  EXPECT_EQ(empty.numTriangles(), 0u);
  Mesh box = boxMesh(Isometry3::Identity(), kThinSize);
  Mesh bad_index = box;
  bad_index.f(3, 1) = 8;
  EXPECT_THROW(MeshCollider(model(), bad_index.v, bad_index.f), InputError);
  bad_index.f(3, 1) = -1;
  EXPECT_THROW(MeshCollider(model(), bad_index.v, bad_index.f), InputError);
  Mesh bad_vertex = box;
  bad_vertex.v(2, 0) = std::nan("");
  EXPECT_THROW(MeshCollider(model(), bad_vertex.v, bad_vertex.f), InputError);
}

// ---- empty and invalid clouds ---------------------------------------------------

TEST(CloudCollider, EmptyCloudCollidesWithNothing) {
  const CloudCollider empty(model(), Eigen::MatrixX3d(0, 3));
  EXPECT_EQ(empty.numPoints(), 0u);
  for (const Isometry3& T : scenePoses()) {
    EXPECT_FALSE(empty.collides(T, openWidth()));
    EXPECT_EQ(empty.countPointsInside(T, model().gripper().widthMin()), 0u);
  }
  // A cloud of invalid depth only is empty too.
  Eigen::MatrixX3d nan_cloud = Eigen::MatrixX3d::Constant(5, 3, std::nan(""));
  const CloudCollider invalid(model(), nan_cloud);
  EXPECT_EQ(invalid.numPoints(), 0u);
  EXPECT_FALSE(invalid.collides(Isometry3::Identity(), openWidth()));
}

TEST(CloudCollider, PclCloudSkipsNanPoints) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.push_back(pcl::PointXYZ(0.0f, 0.0f, -0.13f));  // in the palm
  cloud.push_back(pcl::PointXYZ(std::nanf(""), 0.0f, 0.0f));
  cloud.push_back(pcl::PointXYZ(0.0f, 0.0f, 0.5f));  // far in front
  const CloudCollider collider(model(), cloud);
  EXPECT_EQ(collider.numPoints(), 2u);
  EXPECT_EQ(collider.countPointsInside(Isometry3::Identity(), openWidth()), 1u);
}

// ---- FCL against brute force, random poses and cloud ----------------------------

TEST(CloudCollider, AgreesWithBruteForceOnRandomPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixX3d cloud(2000, 3);
  for (Eigen::Index r = 0; r < cloud.rows(); ++r) cloud.row(r) << 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng);
  std::vector<Isometry3> poses;
  std::vector<double> widths;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    poses.push_back(pose(q.toRotationMatrix(), {0.55 * u(rng), 0.55 * u(rng), 0.55 * u(rng)}));
    widths.push_back(0.016 + 0.0417 * (0.5 + 0.5 * u(rng)));
  }
  for (double radius : {0.0, 0.003}) {
    CollisionConfig c;
    c.point_radius = radius;
    const CloudCollider strict(model(), cloud, c);
    c.allowed_points = 3;
    const CloudCollider tolerant(model(), cloud, c);
    int agree = 0, colliding = 0, exact_counts = 0;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const std::size_t expected = bruteForceCount(cloud, poses[i], widths[i], radius);
      const bool hit = strict.collides(poses[i], widths[i]);
      agree += hit == (expected > 0) ? 1 : 0;
      agree += tolerant.collides(poses[i], widths[i]) == (expected > 3) ? 1 : 0;
      exact_counts += strict.countPointsInside(poses[i], widths[i]) == expected ? 1 : 0;
      colliding += hit ? 1 : 0;
    }
    // Exact primitives (sphere-box): every answer agrees, not just 99%.
    EXPECT_EQ(agree, 1000) << "radius " << radius;
    EXPECT_EQ(exact_counts, 500) << "radius " << radius;
    // Both outcomes are well represented.
    EXPECT_GT(colliding, 100) << "radius " << radius;
    EXPECT_LT(colliding, 400) << "radius " << radius;
  }
}

TEST(CloudCollider, ConcurrentQueriesAgreeWithSerialOnes) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixX3d cloud(3000, 3);
  for (Eigen::Index r = 0; r < cloud.rows(); ++r) cloud.row(r) << 0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng);
  const CloudCollider collider(model(), cloud);
  std::vector<Isometry3> poses;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
    poses.push_back(pose(q.toRotationMatrix(), {0.5 * u(rng), 0.5 * u(rng), 0.5 * u(rng)}));
  }
  std::vector<std::size_t> serial(poses.size()), parallel(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) serial[i] = collider.countPointsInside(poses[i], openWidth());
  auto work = [&](std::size_t begin) {
    PlacedGripper placed(collider.model());
    for (std::size_t i = begin; i < poses.size(); i += 2) {
      placed.place(poses[i], openWidth());
      parallel[i] = collider.countPointsInside(placed);
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  EXPECT_EQ(serial, parallel);
}

// ---- two grippers (dual arm) ------------------------------------------------------

TEST(GripperPair, SideBySideOneCentimetreApartIsFreeOverlappingCollides) {
  // The widest box is the wrist, 12 cm along x and y: centres 13 cm apart leave 1 cm.
  for (const Isometry3& W : scenePoses()) {
    for (int k = 0; k < 2; ++k) {
      const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k);
      const Isometry3 Ta = W;
      const Isometry3 Tb = W * pose(Eigen::Matrix3d::Identity(), 0.13 * axis);
      EXPECT_FALSE(grippersCollide(model(), Ta, openWidth(), model(), Tb, openWidth()));
      PlacedGripper a(model()), b(model());
      a.place(Ta, openWidth());
      b.place(Tb, openWidth());
      EXPECT_NEAR(grippersDistance(a, b), 0.01, 1e-5);
      EXPECT_FALSE(grippersCollide(a, b, 0.009));
      EXPECT_TRUE(grippersCollide(a, b, 0.011));  // closer than the clearance
      const Isometry3 Tc = W * pose(Eigen::Matrix3d::Identity(), 0.11 * axis);
      EXPECT_TRUE(grippersCollide(model(), Ta, openWidth(), model(), Tc, openWidth()));
      b.place(Tc, openWidth());
      EXPECT_DOUBLE_EQ(grippersDistance(a, b), 0.0);
    }
  }
}

TEST(GripperPair, FacingGrippersRotatedByPi) {
  // Gripper b approaches against a (rotated by pi about x): tips 1 cm apart are
  // free, tips passing each other collide, and a gripper never is free of itself.
  for (const Isometry3& W : scenePoses()) {
    const Isometry3 Ta = W;
    const Isometry3 Tb_free = W * pose(rot(kPi, Eigen::Vector3d::UnitX()), {0.0, 0.0, 0.01});
    const Isometry3 Tb_hit = W * pose(rot(kPi, Eigen::Vector3d::UnitX()), {0.0, 0.0, -0.01});
    EXPECT_FALSE(grippersCollide(model(), Ta, openWidth(), model(), Tb_free, openWidth()));
    EXPECT_TRUE(grippersCollide(model(), Ta, openWidth(), model(), Tb_hit, openWidth()));
    EXPECT_TRUE(grippersCollide(model(), Ta, openWidth(), model(), Ta, openWidth()));
  }
  EXPECT_THROW(grippersCollide(model(), Isometry3::Identity(), 0.03, model(), translation(1, 0, 0), 0.03, -0.01),
               InputError);
}

// ---- speed ------------------------------------------------------------------------

TEST(CloudCollider, SpeedOn50kPoints) {
  // A tabletop scene: 40k points on a 0.8 x 0.8 m table, 10k on an 8 cm wide,
  // 20 cm tall cylinder standing on it; grasps around the cylinder, half of
  // them side grasps with the tips 1 cm off its surface (mostly free).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::MatrixX3d cloud(50000, 3);
  for (Eigen::Index r = 0; r < 40000; ++r) cloud.row(r) << 0.4 * u(rng), 0.4 * u(rng), 0.0;
  for (Eigen::Index r = 40000; r < 50000; ++r) {
    const double a = kPi * u(rng);
    cloud.row(r) << 0.04 * std::cos(a), 0.04 * std::sin(a), 0.1 + 0.1 * u(rng);
  }
  std::vector<Isometry3> poses;
  for (int i = 0; i < 2000; ++i) {
    if (i % 2 == 0) {
      const double a = kPi * u(rng);
      Eigen::Matrix3d R;
      const Eigen::Vector3d z(-std::cos(a), -std::sin(a), 0.0), y(0, 0, 1);
      R << y.cross(z), y, z;
      poses.push_back(pose(R, {0.05 * std::cos(a), 0.05 * std::sin(a), 0.12 + 0.05 * u(rng)}));
    } else {
      const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
      poses.push_back(pose(q.toRotationMatrix(), {0.08 * u(rng), 0.08 * u(rng), 0.12 + 0.1 * u(rng)}));
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  const CloudCollider collider(model(), cloud);
  const auto t1 = std::chrono::steady_clock::now();
  PlacedGripper placed(collider.model());
  int colliding = 0;
  double free_us = 0.0;
  for (const Isometry3& T : poses) {
    const auto q0 = std::chrono::steady_clock::now();
    placed.place(T, openWidth());
    const bool hit = collider.collides(placed);
    if (!hit) free_us += std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - q0).count();
    colliding += hit ? 1 : 0;
  }
  const auto t2 = std::chrono::steady_clock::now();
  std::size_t total = 0;
  for (const Isometry3& T : poses) total += collider.countPointsInside(T, openWidth());
  const auto t3 = std::chrono::steady_clock::now();
  const double build_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double strict_us = std::chrono::duration<double, std::micro>(t2 - t1).count() / static_cast<double>(poses.size());
  const double count_us = std::chrono::duration<double, std::micro>(t3 - t2).count() / static_cast<double>(poses.size());
  const double free_avg_us = free_us / static_cast<double>(static_cast<int>(poses.size()) - colliding);
  std::printf("[ speed    ] 50k points: build %.1f ms; strict query %.1f us (free poses %.1f us); "
              "full count %.1f us (%d of %zu poses collide, %zu points inside in all)\n",
              build_ms, strict_us, free_avg_us, count_us, colliding, poses.size(), total);
  EXPECT_GT(colliding, 200);
  EXPECT_LT(colliding, 1800);
  // Generous ceiling (sanitizer and debug builds included); Release is ~100x under it.
  EXPECT_LT(strict_us, 2000.0);
}

namespace {
/// A table top at z = -0.15 m (base frame) sampled every 1 cm, x 0.3..1.0, y -0.6..0.6.
pcl::PointCloud<pcl::PointXYZ> tableTop() {
  pcl::PointCloud<pcl::PointXYZ> c;
  for (double x = 0.3; x <= 1.0; x += 0.01)
    for (double y = -0.6; y <= 0.6; y += 0.01) c.push_back(pcl::PointXYZ(float(x), float(y), -0.15f));
  return c;
}
void addBlob(pcl::PointCloud<pcl::PointXYZ>& c, const Eigen::Vector3d& at, int n) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.01, 0.01);
  for (int i = 0; i < n; ++i) c.push_back(pcl::PointXYZ(float(at.x() + u(rng)), float(at.y() + u(rng)), float(at.z() + u(rng))));
}
}  // namespace

TEST(ArmCollider, LinksFollowTheUrdfAndHitPointsOnlyInsideThem) {
  const RobotModel robot = RobotModel::loadDefault();
  const ArmColliderConfig cfg;  // margin 5 mm, 3 points allowed
  const ArmCollider empty(robot, tableTop(), cfg);
  for (Arm arm : {Arm::Left, Arm::Right}) {
    const ArmJoints q = robot.neutral(arm);
    const std::vector<LinkCapsule> links = empty.capsules(arm, q);
    ASSERT_EQ(links.size(), 9u);  // upper shoulder .. wrist (radius 0.06), hand, gripper base
    EXPECT_NEAR(links.front().radius, 0.065, 1e-12);
    EXPECT_TRUE(links.back().beyond_wrist);
    // Neutral holds the arms well above the table.
    EXPECT_FALSE(empty.hit(arm, q)) << *empty.hit(arm, q);
  }
  // Points at the left lower forearm's axis: a hit there, and only for the left arm.
  const ArmJoints q = robot.neutral(Arm::Left);
  const LinkCapsule forearm = empty.capsules(Arm::Left, q)[5];
  ASSERT_EQ(forearm.link, "left_lower_forearm");
  const Eigen::Vector3d mid = (forearm.a + forearm.b) / 2;
  pcl::PointCloud<pcl::PointXYZ> few = tableTop(), many = tableTop(), beside = tableTop();
  addBlob(few, mid, 3);
  addBlob(many, mid, 20);
  const Eigen::Vector3d side = (forearm.b - forearm.a).unitOrthogonal();
  addBlob(beside, mid + (forearm.radius + 0.02) * side, 20);  // 2 cm outside its surface (blob half-width 1 cm)
  EXPECT_FALSE(ArmCollider(robot, few, cfg).hit(Arm::Left, q));  // within allowed_points
  EXPECT_EQ(ArmCollider(robot, many, cfg).hit(Arm::Left, q).value_or(""), "left_lower_forearm");
  EXPECT_FALSE(ArmCollider(robot, many, cfg).hit(Arm::Right, robot.neutral(Arm::Right)));
  EXPECT_FALSE(ArmCollider(robot, beside, cfg).hit(Arm::Left, q));
  ArmColliderConfig off = cfg;
  off.enabled = false;
  EXPECT_FALSE(ArmCollider(robot, many, off).hit(Arm::Left, q));
}

TEST(ArmCollider, ReachRejectsAGraspWhoseArmPathCrossesAnObstacle) {
  const RobotModel robot = RobotModel::loadDefault();
  KinematicsWorkspace ws(robot);
  const SelectionConfig cfg;
  // A top-down grasp in front of the left arm, 10 cm above the table.
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();  // approach -z
  T.translation() = Eigen::Vector3d(0.65, 0.25, -0.05);
  const ArmCollider clear(robot, tableTop(), cfg.arm_links);
  const auto ok = reachWithArm(robot, ws, Arm::Left, T, 0.10, cfg, &clear);
  ASSERT_TRUE(ok);
  // An obstacle where the elbow passes half way from neutral to the via pose.
  const ArmJoints half = 0.5 * (robot.neutral(Arm::Left) + ok->q_via);
  const LinkCapsule elbow = clear.capsules(Arm::Left, half)[3];
  pcl::PointCloud<pcl::PointXYZ> cloud = tableTop();
  addBlob(cloud, (elbow.a + elbow.b) / 2, 30);
  const ArmCollider blocked(robot, cloud, cfg.arm_links);
  std::string why;
  EXPECT_FALSE(reachWithArm(robot, ws, Arm::Left, T, 0.10, cfg, &blocked, &why));
  EXPECT_EQ(why.rfind("path to the via pose: left_", 0), 0u) << why;  // the leg, then the link
  EXPECT_TRUE(reachWithArm(robot, ws, Arm::Left, T, 0.10, cfg));  // without the check it still reaches
}

TEST(ArmCollider, TheOpenGripperCountsOnTheWayToThePreGraspButNotOnTheFinalApproach) {
  const RobotModel robot = RobotModel::loadDefault();
  const GripperModel gripper = GripperModel::loadDefault();
  KinematicsWorkspace ws(robot);
  const ArmJoints q = robot.neutral(Arm::Right);
  const Isometry3 T = forwardKinematics(robot, ws, Arm::Right, q);
  // A blob where the +y finger's pad is, at the open width.
  const GripperBox* pad = nullptr;
  for (const GripperBox& b : gripper.boxes())
    if (b.name == "pad" && b.side == 1) pad = &b;
  ASSERT_NE(pad, nullptr);
  pcl::PointCloud<pcl::PointXYZ> cloud = tableTop();
  const Eigen::Vector3d at = T * gripper.T_grasp_box(*pad, gripper.widthMax()).translation();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.002, 0.002);
  for (int i = 0; i < 20; ++i) cloud.push_back(pcl::PointXYZ(float(at.x() + u(rng)), float(at.y() + u(rng)), float(at.z() + u(rng))));
  const ArmColliderConfig cfg;
  const ArmCollider with_gripper(robot, cloud, cfg, &gripper);
  EXPECT_EQ(with_gripper.hit(Arm::Right, q).value_or(""), "gripper pad");
  EXPECT_FALSE(with_gripper.hit(Arm::Right, q, /*up_to_wrist=*/true));  // the final approach: the grasp check's job
  EXPECT_FALSE(ArmCollider(robot, cloud, cfg).hit(Arm::Right, q));       // links only: the blob is between the fingers' links
}

TEST(ArmCollider, TheRobotsOwnTorsoIsAnObstacleForEveryLinkNotMountedOnIt) {
  const RobotModel robot = RobotModel::loadDefault();
  const ArmColliderConfig cfg;
  const ArmCollider collider(robot, tableTop(), cfg);
  ASSERT_EQ(collider.body().size(), 1u);
  const BodyBox& torso = collider.body().front();
  EXPECT_EQ(torso.link, "torso");
  EXPECT_NEAR(torso.half.z(), 0.35, 1e-12);
  std::mt19937 rng(11);
  int inside = 0, reported = 0;
  for (Arm arm : {Arm::Left, Arm::Right}) {
    EXPECT_FALSE(collider.hit(arm, robot.neutral(arm)));
    // At zero the arm stretches out sideways: every link clears the torso, so all are checked.
    for (const LinkCapsule& c : collider.capsules(arm, ArmJoints::Zero())) EXPECT_TRUE(c.checks_body) << c.link;
    for (int n = 0; n < 1500; ++n) {
      ArmJoints q;
      for (int j = 0; j < 7; ++j) {
        std::uniform_real_distribution<double> u(robot.lowerLimits(arm)[j], robot.upperLimits(arm)[j]);
        q[j] = u(rng);
      }
      // A checked link whose axis midpoint is deep inside the box must be reported.
      bool deep = false;
      for (const LinkCapsule& c : collider.capsules(arm, q)) {
        const Eigen::Vector3d local = torso.T_base_box.inverse() * ((c.a + c.b) / 2);
        deep |= c.checks_body && (local.cwiseAbs().array() < torso.half.array() - 0.02).all();
      }
      if (!deep) continue;
      ++inside;
      const std::string what = collider.hit(arm, q).value_or("");
      reported += what.find(" against torso") != std::string::npos;
    }
  }
  EXPECT_GT(inside, 20);
  EXPECT_EQ(reported, inside);
}

namespace {
/// The camera-facing half (z >= 0) of a horizontal cylinder along x, radius
/// 8 mm, 10 cm long, at the origin: what a camera above sees of a handle.
pcl::PointCloud<pcl::PointXYZ> handleTopHalf() {
  pcl::PointCloud<pcl::PointXYZ> c;
  for (double x = -0.05; x <= 0.05; x += 0.001)
    for (double a = 0; a <= M_PI; a += 0.001 / 0.008)
      c.push_back(pcl::PointXYZ(float(x), float(0.008 * std::cos(a)), float(0.008 * std::sin(a))));
  return c;
}
/// Fingers closing vertically around that handle, approaching along +y, the
/// grasp centre on the handle's axis raised by `lift` (m).
Isometry3 verticalSqueeze(double lift) {
  Isometry3 T = Isometry3::Identity();
  T.linear().col(1) = Eigen::Vector3d::UnitZ();   // fingers close along base z
  T.linear().col(2) = Eigen::Vector3d::UnitY();   // approach along base y
  T.linear().col(0) = -Eigen::Vector3d::UnitX();  // y x z
  T.translation() = Eigen::Vector3d(0, 0.0185, lift);  // grasp centre 18.5 mm behind the tips, on the axis
  return T;
}
}  // namespace

TEST(OcclusionShadow, FillsEachCameraRayBehindTheVisibleSurface) {
  const Eigen::Vector3d camera(0, 0, 0.5);
  const std::vector<Eigen::Vector3d> surface = {{0, 0, 0.008}, {0.0005, 0, 0.008}, {0.02, 0, 0.0}};
  const ShadowConfig cfg{0.015, 0.003};
  const pcl::PointCloud<pcl::PointXYZ> shadow = occlusionShadow(surface, camera, cfg);
  ASSERT_EQ(shadow.size(), 10u);  // the second point shares the first one's 3 mm voxel; 5 layers each
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(shadow[i].z, 0.008 - 0.003 * (i + 1), 1e-6);  // straight down the ray below the camera
    EXPECT_NEAR(shadow[i].x, 0.0, 1e-6);
  }
  // Off-axis: along the ray, away from the camera.
  const Eigen::Vector3d last(shadow[9].x, shadow[9].y, shadow[9].z);
  EXPECT_NEAR((last - surface[2]).norm(), 0.015, 1e-6);
  EXPECT_NEAR((last - camera).normalized().dot((surface[2] - camera).normalized()), 1.0, 1e-9);
  EXPECT_TRUE(occlusionShadow(surface, camera, ShadowConfig{0.0, 0.003}).empty());
  EXPECT_THROW(ShadowConfig({0.01, 0.0}).validate(), InputError);
  EXPECT_THROW(ShadowConfig({-0.01, 0.003}).validate(), InputError);
  ShadowConfig dual;
  dual.depth_dual = std::nan("");
  EXPECT_THROW(dual.validate(), InputError);
}

TEST(OcclusionShadow, APadInAHandlesUnseenUndersideCollidesOnlyWithTheShadow) {
  const GripperModel gripper = GripperModel::loadDefault();
  const GripperCollisionModel model(gripper);
  const pcl::PointCloud<pcl::PointXYZ> seen = handleTopHalf();
  pcl::PointCloud<pcl::PointXYZ> with_shadow = seen;
  std::vector<Eigen::Vector3d> surface;
  for (const auto& p : seen.points) surface.emplace_back(p.x, p.y, p.z);
  with_shadow += occlusionShadow(surface, Eigen::Vector3d(0, 0, 0.5), ShadowConfig{0.015, 0.003});  // about the handle's thickness
  const CollisionConfig strict{0.0, 2, 0.0};
  const CloudCollider cloud(model, seen, strict), shadowed(model, with_shadow, strict);
  const double open = gripper.widthMax();  // 57.7 mm: the pads' inner faces 28.85 mm above and below the centre
  // Centre 24 mm above the axis: the lower pad spans z -11.35 .. -4.85 mm, 3 mm into the handle's underside.
  const Isometry3 low_pad_inside = verticalSqueeze(0.024);
  EXPECT_FALSE(cloud.collides(low_pad_inside, open));  // the camera saw nothing there
  EXPECT_TRUE(shadowed.collides(low_pad_inside, open));
  // Centre on the axis: both pads 20 mm clear of the handle, free either way.
  EXPECT_FALSE(cloud.collides(verticalSqueeze(0.0), open));
  EXPECT_FALSE(shadowed.collides(verticalSqueeze(0.0), open));
  // What the real handle says: the whole cylinder.
  pcl::PointCloud<pcl::PointXYZ> whole = seen;
  for (const auto& p : seen.points) whole.push_back(pcl::PointXYZ(p.x, p.y, -p.z));
  const CloudCollider truth(model, whole, strict);
  EXPECT_TRUE(truth.collides(low_pad_inside, open));
  EXPECT_FALSE(truth.collides(verticalSqueeze(0.0), open));
}

TEST(OcclusionShadow, HiddenDepthIsHowFarBehindTheNearestSurfaceOnItsRayAPointLies) {
  const Eigen::Vector3d camera(0, 0, 1.0);
  // A 4 cm square plate half a metre under the camera, a point every 2 mm.
  std::vector<Eigen::Vector3d> plate;
  for (double x = -0.02; x <= 0.02 + 1e-9; x += 0.002)
    for (double y = -0.02; y <= 0.02 + 1e-9; y += 0.002) plate.emplace_back(x, y, 0.5);
  EXPECT_NEAR(hiddenDepth(plate, camera, Eigen::Vector3d(0, 0, 0.45), 0.004), 0.05, 1e-9);   // 5 cm under it
  EXPECT_NEAR(hiddenDepth(plate, camera, Eigen::Vector3d(0.01, 0, 0.3), 0.004), 0.2, 1e-3);  // off the axis
  EXPECT_EQ(hiddenDepth(plate, camera, Eigen::Vector3d(0, 0, 0.6), 0.004), 0.0);    // in front of it
  EXPECT_EQ(hiddenDepth(plate, camera, Eigen::Vector3d(0.05, 0, 0.45), 0.004), 0.0);  // beside its shadow
  EXPECT_EQ(hiddenDepth({}, camera, Eigen::Vector3d(0, 0, 0.45), 0.004), 0.0);
}

TEST(CloudCollider, AGraspFreeWhereItEndsCollidesOnAnApproachThatSweepsAPadThroughSomething) {
  // A small block in the recess behind the +y pad (between the pad's face
  // plane and the finger's inner face, 3.3 to 10.7 cm behind the tips): the
  // open gripper at the grasp is clear of it, the pad coming down from the
  // pre-grasp is not.
  for (const Isometry3& W : scenePoses()) {
    const Eigen::MatrixX3d cloud =
        boxSurfaceCloud(W * translation(0.0, 0.032, -0.07), Eigen::Vector3d(0.01, 0.004, 0.01), 0.001);
    const CloudCollider collider(model(), cloud);
    EXPECT_FALSE(collider.collides(W, openWidth()));
    EXPECT_FALSE(collider.collidesOnApproach(W, openWidth(), 0.10, 0.0));  // step 0: the grasp alone
    EXPECT_TRUE(collider.collidesOnApproach(W, openWidth(), 0.10, 0.005));
    // From a pre-grasp 2 cm back the pad stops short of it.
    EXPECT_FALSE(collider.collidesOnApproach(W, openWidth(), 0.02, 0.005));
  }
}
