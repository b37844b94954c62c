// Dual-arm pair selection on hand-made cases: surface normals of an observed
// cloud, contacts with sign-ambiguous normals, and the widest pair that is
// collision-free and in force closure, the two arms kept apart on the way.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Geometry>

#include "support/box_surface.hpp"
#include "unidiff/collision/arm_pair.hpp"
#include "unidiff/collision/gripper_collision_model.hpp"
#include "unidiff/selection/dual_arm.hpp"

using namespace unidiff;
using unidiff::test::boxSurface;

namespace {

/// A gripper approaching straight down (-z of the base) with its grasp centre
/// at `centre`, the pads closing along base x.
Isometry3 topGrasp(const GripperModel& g, const Eigen::Vector3d& centre) {
  Isometry3 T = Isometry3::Identity();
  // grasp z (approach) = base -z, grasp y (closing) = base x.
  T.linear().col(0) = Eigen::Vector3d(0, 1, 0);
  T.linear().col(1) = Eigen::Vector3d(1, 0, 0);
  T.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  T.translation() = centre - T.linear() * g.graspCentre();
  return T;
}

}  // namespace

TEST(EstimateSurface, NormalsOfAnObservedBoxFaceTheCamera) {
  // The top and the front (-x) face of a 10 cm box, seen from a camera up and in front of it.
  std::vector<Eigen::Vector3d> pts;
  for (double u = -0.05; u <= 0.05 + 1e-9; u += 0.004)
    for (double v = -0.05; v <= 0.05 + 1e-9; v += 0.004) {
      pts.emplace_back(u, v, 0.05);   // top
      pts.emplace_back(-0.05, u, v);  // front
    }
  const SurfacePoints s = estimateSurface(pts, Eigen::Vector3d(-1.0, 0.0, 1.0), 0.01);
  ASSERT_EQ(s.size(), pts.size());
  int top_ok = 0, front_ok = 0, top = 0, front = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Eigen::Vector3d& p = s.point(i);
    if (std::abs(p.z() - 0.05) < 1e-9 && p.x() > -0.045) top_ok += s.normal(i).z() > 0.99, ++top;
    if (std::abs(p.x() + 0.05) < 1e-9 && p.z() < 0.045) front_ok += s.normal(i).x() < -0.99, ++front;
  }
  EXPECT_EQ(top_ok, top);
  EXPECT_EQ(front_ok, front);
}

TEST(EstimateSurface, ASparseCloudTakesItsNormalsFromADenserOne) {
  // A flat patch (normal +z) sampled 8 mm x 12 mm apart, as P is on a
  // laptop, with half a millimetre of depth noise; and at 1 mm.
  std::vector<Eigen::Vector3d> sparse, dense;
  for (double u = -0.06; u <= 0.06 + 1e-9; u += 0.008)
    for (double v = -0.06; v <= 0.06 + 1e-9; v += 0.012)
      sparse.emplace_back(u, v, 0.0005 * std::sin(370 * u + 530 * v));
  for (double u = -0.065; u <= 0.065 + 1e-9; u += 0.001)
    for (double v = -0.065; v <= 0.065 + 1e-9; v += 0.001) dense.emplace_back(u, v, 0.0005);
  const Eigen::Vector3d camera(0, 0, 1);
  const auto levelShare = [](const SurfacePoints& s) {
    int level = 0;
    for (std::size_t i = 0; i < s.size(); ++i) level += s.normal(i).z() > 0.99;
    return static_cast<double>(level) / static_cast<double>(std::max<std::size_t>(1, s.size()));
  };
  const SurfacePoints own = estimateSurface(sparse, camera, 0.01);
  const SurfacePoints from_dense = estimateSurface(sparse, camera, 0.01, &dense);
  ASSERT_EQ(from_dense.size(), sparse.size());
  EXPECT_LT(levelShare(own), 0.1);  // a 10 mm neighbourhood here is one row: its PCA normal lies across it
  EXPECT_EQ(levelShare(from_dense), 1.0);
}

TEST(PadContacts, SignAmbiguousNormalsAreOrientedToThePads) {
  const GripperModel g = GripperModel::loadDefault();
  const Eigen::Vector3d c = g.graspCentre();
  // A 2 cm thick block between the pads whose normals all point inwards, as a PCA estimate may.
  const SurfacePoints inward = boxSurface(c - Eigen::Vector3d(0.015, 0.01, 0.015), c + Eigen::Vector3d(0.015, 0.01, 0.015), 0.001, 0, -1.0);
  const PadContacts strict = findPadContacts(g, inward, Isometry3::Identity(), g.widthMax());
  EXPECT_TRUE(strict.plus.empty());  // no surface faces the +y pad
  PadContactConfig cfg;
  cfg.orient_to_pads = true;
  const PadContacts oriented = findPadContacts(g, inward, Isometry3::Identity(), g.widthMax(), cfg);
  ASSERT_FALSE(oriented.plus.empty());
  ASSERT_FALSE(oriented.minus.empty());
  for (const Contact& k : oriented.plus) EXPECT_NEAR(k.normal.y(), -1.0, 1e-12);  // the +y pad pushes along -y
  for (const Contact& k : oriented.minus) EXPECT_NEAR(k.normal.y(), 1.0, 1e-12);
  EXPECT_NEAR(oriented.width, 0.02, 1e-9);
}

class WidestPair : public ::testing::Test {
 protected:
  // A bar 2 x 40 x 2 cm along base y; one point contact per pad, so no single
  // gripper is in force closure on its own (two point contacts), but two
  // grippers far apart along the bar are.
  WidestPair()
      : model(GripperModel::loadDefault()),
        bar(boxSurface(Eigen::Vector3d(-0.01, -0.2, -0.01), Eigen::Vector3d(0.01, 0.2, 0.01), 0.002)) {
    contacts.max_patch_points = 1;
  }
  PairCandidate at(double y) const {
    const Isometry3 T = topGrasp(model.gripper(), Eigen::Vector3d(0, y, 0));
    const PadContacts pc = findPadContacts(model.gripper(), bar, T, model.gripper().widthMax(), contacts);
    PairCandidate c{T, 0.0, pc.plus, std::nullopt};
    c.contacts.insert(c.contacts.end(), pc.minus.begin(), pc.minus.end());
    return c;
  }
  std::optional<PairChoice> choose(const std::vector<PairCandidate>& l, const std::vector<PairCandidate>& r,
                                   double clearance = 0.01) {
    return widestStablePair(l, r, model, clearance, Eigen::Vector3d::Zero(), 0.2, ForceClosureConfig{}, &counts);
  }
  GripperCollisionModel model;
  SurfacePoints bar;
  PadContactConfig contacts;
  PairCounts counts;
};

TEST_F(WidestPair, TwoPointContactGrippersAloneAreNotInForceClosureTogetherTheyAre) {
  const PairCandidate a = at(0.18), b = at(-0.18);
  ASSERT_EQ(a.contacts.size(), 2u);
  ASSERT_EQ(b.contacts.size(), 2u);
  EXPECT_EQ(ferrariCannyEpsilon(a.contacts, Eigen::Vector3d::Zero(), 0.5, 8, 0.2), 0.0);
  std::vector<Contact> four = a.contacts;
  four.insert(four.end(), b.contacts.begin(), b.contacts.end());
  EXPECT_GT(ferrariCannyEpsilon(four, Eigen::Vector3d::Zero(), 0.5, 8, 0.2), 1e-3);
}

TEST_F(WidestPair, TheWidestPairHoldingTheObjectWinsAPairInTheAirDoesNot) {
  // Right candidates: beyond the bar's end (touches nothing, the widest), at
  // the far end, near the middle.
  const auto choice = choose({at(0.18)}, {at(-0.26), at(-0.18), at(-0.05)});
  ASSERT_TRUE(choice.has_value());
  EXPECT_EQ(choice->left, 0u);
  EXPECT_EQ(choice->right, 1u);
  EXPECT_NEAR(choice->distance, 0.36, 1e-9);
  EXPECT_GT(choice->epsilon, 1e-3);
  EXPECT_EQ(counts.pairs, 3);
  EXPECT_EQ(counts.visited, 2);  // the pair in the air, then the winner; the narrow one is never evaluated
}

TEST_F(WidestPair, TwoUprightPinchesGoBeforeAWiderPairOfLevelOnes) {
  // Pinching the bar from its side, approaching along base x, closing along base z: the lower pad
  // carries the weight on its face.
  const auto side = [&](double y, double upright_tilt_deg) {
    Isometry3 T = Isometry3::Identity();
    T.linear().col(0) = Eigen::Vector3d(0, 1, 0);
    T.linear().col(1) = Eigen::Vector3d(0, 0, 1);
    T.linear().col(2) = Eigen::Vector3d(1, 0, 0);
    T.translation() = Eigen::Vector3d(0, y, 0) - T.linear() * model.gripper().graspCentre();
    const PadContacts pc = findPadContacts(model.gripper(), bar, T, model.gripper().widthMax(), contacts);
    PairCandidate c{T, 0.0, pc.plus, std::nullopt};
    c.contacts.insert(c.contacts.end(), pc.minus.begin(), pc.minus.end());
    c.upright = closesWithin(T, Eigen::Vector3d::UnitZ(), upright_tilt_deg);
    return c;
  };
  EXPECT_TRUE(side(0.10, 45).upright);
  EXPECT_FALSE(side(0.10, 0).upright);
  EXPECT_FALSE(at(0.18).upright);
  EXPECT_TRUE(closesWithin(topGrasp(model.gripper(), Eigen::Vector3d::Zero()), Eigen::Vector3d::UnitX(), 1.0));
  const auto both = choose({at(0.18), side(0.10, 45)}, {at(-0.18), side(-0.10, 45)});
  ASSERT_TRUE(both.has_value());
  EXPECT_EQ(both->left, 1u);
  EXPECT_EQ(both->right, 1u);
  EXPECT_NEAR(both->distance, 0.20, 1e-9);
  EXPECT_GT(both->epsilon, 1e-3);
  // One upright gripper is not enough: the widest pair wins; so it does with the tier off.
  const auto one = choose({at(0.18), side(0.10, 45)}, {at(-0.18), side(-0.10, 0)});
  ASSERT_TRUE(one.has_value());
  EXPECT_EQ(one->left, 0u);
  EXPECT_EQ(one->right, 0u);
  EXPECT_EQ(choose({at(0.18), side(0.10, 0)}, {at(-0.18), side(-0.10, 0)})->left, 0u);
}

TEST_F(WidestPair, GrippersTooCloseCollideAndNoPairIsLeft) {
  // 4 cm apart along the bar: the 4.2 cm wide pads overlap.
  EXPECT_FALSE(choose({at(0.02)}, {at(-0.02)}).has_value());
  EXPECT_EQ(counts.collision_free, 0);
  // Far apart but a clearance wider than the bar: every pair collides.
  EXPECT_FALSE(choose({at(0.18)}, {at(-0.18)}, 0.5).has_value());
  EXPECT_EQ(counts.collision_free, 0);
  EXPECT_TRUE(choose({at(0.18)}, {at(-0.18)}, 0.01).has_value());
}

namespace {

/// A top-down grasp (approach base -z) centred at `at`.
Isometry3 downAt(const Eigen::Vector3d& at) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T.translation() = at;
  return T;
}

/// `arm`'s motion to downAt(at) as the planner solves it (nullopt: unreachable).
std::optional<ArmMotion> motionTo(const RobotModel& robot, Arm arm, const Eigen::Vector3d& at, const ArmCollider& links) {
  KinematicsWorkspace ws(robot);
  const auto sol = reachWithArm(robot, ws, arm, downAt(at), 0.10, SelectionConfig{}, &links);
  if (!sol) return std::nullopt;
  return ArmMotion{arm, robot.neutral(arm), sol->q_via, sol->q_pregrasp, sol->q_grasp};
}

}  // namespace

TEST(ArmsMeet, ArmsReachingAcrossEachOtherMeetArmsOnTheirOwnSidesDoNot) {
  const RobotModel robot = RobotModel::loadDefault();
  pcl::PointCloud<pcl::PointXYZ> far_away;
  far_away.push_back(pcl::PointXYZ(3.0f, 3.0f, 3.0f));
  const ArmCollider links(robot, far_away, ArmColliderConfig{});
  // Each arm in front of its own shoulder, 40 cm apart; then each reaching
  // 15 cm across the robot's mid-plane, to the other arm's side.
  const Eigen::Vector3d left_side(0.65, 0.20, -0.05), right_side(0.65, -0.20, -0.05);
  const Eigen::Vector3d left_across(0.65, -0.15, -0.05), right_across(0.65, 0.15, -0.05);
  const auto l_own = motionTo(robot, Arm::Left, left_side, links), r_own = motionTo(robot, Arm::Right, right_side, links);
  const auto l_x = motionTo(robot, Arm::Left, left_across, links), r_x = motionTo(robot, Arm::Right, right_across, links);
  ASSERT_TRUE(l_own && r_own && l_x && r_x);
  EXPECT_FALSE(armsMeet(links, *l_own, *r_own));
  const auto hit = armsMeet(links, *l_x, *r_x);
  ASSERT_TRUE(hit);
  EXPECT_NE(hit->find("left_"), std::string::npos) << *hit;
  EXPECT_NE(hit->find(" against right_"), std::string::npos) << *hit;
  ArmColliderConfig off;
  off.enabled = false;
  EXPECT_FALSE(armsMeet(ArmCollider(robot, far_away, off), *l_x, *r_x));

  // The pair stage: the crossed pair has the lowest energy and grippers 30 cm
  // apart, but its arms meet; the mixed pairs' grippers are 5 cm apart; the
  // pair on their own sides is left.
  const GripperCollisionModel model(GripperModel::loadDefault());
  const std::vector<PairCandidate> left = {{downAt(left_across), -5.0, {}, l_x}, {downAt(left_side), 0.0, {}, l_own}};
  const std::vector<PairCandidate> right = {{downAt(right_across), -5.0, {}, r_x}, {downAt(right_side), 0.0, {}, r_own}};
  PairCounts counts;
  const auto checked = lowestEnergyPair(left, right, model, 0.01, &counts, ArmPairCheck{&links});
  ASSERT_TRUE(checked);
  EXPECT_EQ(checked->left, 1u);
  EXPECT_EQ(checked->right, 1u);
  EXPECT_EQ(counts.visited, 4);
  EXPECT_EQ(counts.arms_meet, 1);
  EXPECT_EQ(counts.collision_free, 1);
  const auto unchecked = lowestEnergyPair(left, right, model, 0.01, &counts);
  ASSERT_TRUE(unchecked);
  EXPECT_EQ(unchecked->left, 0u);
  EXPECT_EQ(unchecked->right, 0u);
}
