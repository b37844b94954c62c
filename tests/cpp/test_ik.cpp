// Inverse kinematics: statistical success floor on random reachable poses
// (fixed seeds), unreachable and invalid targets, limits always respected.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <sstream>
#include <vector>

#include "unidiff/bench/ik_benchmark.hpp"
#include "unidiff/robot/cartesian_path.hpp"
#include "unidiff/robot/inverse_kinematics.hpp"
#include "unidiff/robot/kinematics.hpp"
#include "unidiff/robot/robot_model.hpp"
#include "unidiff/selection/single_arm.hpp"

using namespace unidiff;

namespace {

const Arm kArms[] = {Arm::Left, Arm::Right};

ArmJoints randomJoints(const RobotModel& model, Arm arm, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ArmJoints q;
  for (int i = 0; i < kArmJoints; ++i)
    q[i] = model.lowerLimits(arm)[i] + u(rng) * (model.upperLimits(arm)[i] - model.lowerLimits(arm)[i]);
  return q;
}

/// Reproducible config for tests: restarts bind, the time budget is only a
/// safety net far above what the restarts need.
IkConfig testConfig() {
  IkConfig cfg;
  cfg.time_budget_ms = 1000.0;
  cfg.max_restarts = 40;
  cfg.seed = 42;
  return cfg;
}

/// Checks the result's reported errors against an independent FK.
void expectHonestResiduals(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const Isometry3& target,
                           const IkResult& r) {
  const Isometry3 T = forwardKinematics(model, ws, arm, r.q);
  EXPECT_NEAR((T.translation() - target.translation()).norm(), r.position_error, 1e-9);
  EXPECT_NEAR(rotationAngle(T.linear(), target.linear()), r.orientation_error, 1e-6);
}

}  // namespace

TEST(InverseKinematics, SolvesPosesOfRandomConfigurations) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  const IkConfig cfg = testConfig();
  const int n = 1000;
  for (Arm arm : kArms) {
    std::mt19937_64 rng(arm == Arm::Left ? 2024 : 2025);
    int ok = 0, restarts = 0;
    std::vector<double> times;
    for (int k = 0; k < n; ++k) {
      const ArmJoints q_true = randomJoints(model, arm, rng);
      const Isometry3 target = forwardKinematics(model, ws, arm, q_true);
      const IkResult r = solveIk(model, ws, arm, target, cfg);  // seeded from the neutral pose
      ASSERT_TRUE(model.withinLimits(arm, r.q)) << r.q.transpose();
      if (r.solved()) {
        EXPECT_LE(r.position_error, cfg.position_tolerance);
        EXPECT_LE(r.orientation_error, cfg.orientation_tolerance);
      }
      if (r.solved() && r.position_error < 1e-3 && r.orientation_error < 0.01) ++ok;
      if (k % 100 == 0) expectHonestResiduals(model, ws, arm, target, r);
      restarts += r.restarts;
      times.push_back(r.time_ms);
    }
    std::sort(times.begin(), times.end());
    const double rate = double(ok) / n;
    std::printf("[ ik ] %s arm: solved %d / %d (%.1f%%), mean restarts %.2f, median %.3f ms, p95 %.3f ms\n",
                armName(arm), ok, n, 100.0 * rate, double(restarts) / n, times[n / 2], times[n * 95 / 100]);
    EXPECT_GE(rate, 0.99) << armName(arm);
  }
}

TEST(InverseKinematics, NloptAloneSolvesToo) {
  // Without the Newton steps every attempt is NLopt's SLSQP alone: the
  // fallback must stand on its own.
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  IkConfig cfg = testConfig();
  cfg.newton_iterations = 0;
  cfg.max_evaluations_per_attempt = 150;
  std::mt19937_64 rng(77);
  const int n = 300;
  int ok = 0;
  for (int k = 0; k < n; ++k) {
    const Arm arm = k % 2 ? Arm::Left : Arm::Right;
    const Isometry3 target = forwardKinematics(model, ws, arm, randomJoints(model, arm, rng));
    const IkResult r = solveIk(model, ws, arm, target, cfg);
    ASSERT_TRUE(model.withinLimits(arm, r.q));
    ok += r.solved() ? 1 : 0;
  }
  std::printf("[ ik ] NLopt only: solved %d / %d\n", ok, n);
  EXPECT_GE(double(ok) / n, 0.99);
}

TEST(InverseKinematics, SameSeedSameAnswer) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(9);
  const IkConfig cfg = testConfig();
  for (int k = 0; k < 20; ++k) {
    const Isometry3 target = forwardKinematics(model, ws, Arm::Right, randomJoints(model, Arm::Right, rng));
    const IkResult a = solveIk(model, ws, Arm::Right, target, cfg);
    const IkResult b = solveIk(model, ws, Arm::Right, target, cfg);
    EXPECT_EQ(a.status, b.status);
    EXPECT_EQ(a.restarts, b.restarts);
    EXPECT_EQ(a.q, b.q);
  }
}

TEST(InverseKinematics, SeedAtTheSolutionSolvesAtOnce) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(4);
  for (Arm arm : kArms) {
    const ArmJoints q = randomJoints(model, arm, rng);
    const Isometry3 target = forwardKinematics(model, ws, arm, q);
    const IkResult r = solveIk(model, ws, arm, target, testConfig(), &q);
    EXPECT_TRUE(r.solved());
    EXPECT_EQ(r.restarts, 0);
    EXPECT_LT(r.position_error, 1e-9);
    // Seeds at the limits (and beyond: clamped) are fine too.
    const ArmJoints beyond = model.upperLimits(arm).array() + 1.0;
    const IkResult r2 = solveIk(model, ws, arm, target, testConfig(), &beyond);
    EXPECT_TRUE(model.withinLimits(arm, r2.q));
  }
}

TEST(InverseKinematics, UnreachableTargetIsNotConvergedWithinLimits) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  IkConfig cfg = testConfig();
  cfg.max_restarts = 5;
  for (Arm arm : kArms) {
    Isometry3 far = Isometry3::Identity();
    far.translation() = Eigen::Vector3d(2.0, 0.0, 0.3);  // 2 m away: beyond the ~1.2 m reach
    const IkResult r = solveIk(model, ws, arm, far, cfg);
    EXPECT_EQ(r.status, IkStatus::NotConverged);
    EXPECT_TRUE(r.q.allFinite());
    EXPECT_TRUE(model.withinLimits(arm, r.q));
    EXPECT_EQ(r.restarts, cfg.max_restarts);
    EXPECT_GT(r.position_error, 0.5);
    EXPECT_TRUE(std::isfinite(r.orientation_error));
    expectHonestResiduals(model, ws, arm, far, r);
  }
}

TEST(InverseKinematics, TimeBudgetIsHonoured) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  IkConfig cfg;
  cfg.max_restarts = 1000000;
  cfg.time_budget_ms = 20.0;
  Isometry3 far = Isometry3::Identity();
  far.translation() = Eigen::Vector3d(0.0, 0.0, 3.0);
  const IkResult r = solveIk(model, ws, Arm::Left, far, cfg);
  EXPECT_EQ(r.status, IkStatus::NotConverged);
  // The budget is CPU time; wall-clock may be longer on a busy machine.
  EXPECT_LT(r.time_ms, cfg.time_budget_ms + 500.0);
  EXPECT_GT(r.restarts, 0);
  EXPECT_LT(r.restarts, cfg.max_restarts);
  EXPECT_TRUE(model.withinLimits(Arm::Left, r.q));
}

TEST(InverseKinematics, InvalidTargetsAndSeeds) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Isometry3 target = forwardKinematics(model, ws, Arm::Left, model.neutral(Arm::Left));

  Isometry3 bad = target;
  bad.translation().x() = nan;
  IkResult r = solveIk(model, ws, Arm::Left, bad);
  EXPECT_EQ(r.status, IkStatus::InvalidInput);
  EXPECT_TRUE(model.withinLimits(Arm::Left, r.q));
  EXPECT_FALSE(std::isfinite(r.position_error));

  bad = target;
  bad.linear()(0, 0) = nan;
  EXPECT_EQ(solveIk(model, ws, Arm::Left, bad).status, IkStatus::InvalidInput);

  bad = target;
  bad.linear() *= 2.0;  // not a rotation
  EXPECT_EQ(solveIk(model, ws, Arm::Left, bad).status, IkStatus::InvalidInput);

  bad = target;
  bad.linear().col(0) *= -1.0;  // a reflection
  EXPECT_EQ(solveIk(model, ws, Arm::Left, bad).status, IkStatus::InvalidInput);

  ArmJoints nan_seed = model.neutral(Arm::Left);
  nan_seed[3] = nan;
  r = solveIk(model, ws, Arm::Left, target, IkConfig(), &nan_seed);
  EXPECT_EQ(r.status, IkStatus::InvalidInput);
  EXPECT_TRUE(model.withinLimits(Arm::Left, r.q));

  IkConfig cfg;
  cfg.position_tolerance = 0;
  EXPECT_THROW(solveIk(model, ws, Arm::Left, target, cfg), std::invalid_argument);
  EXPECT_STREQ(ikStatusName(IkStatus::InvalidInput), "invalid_input");
}

TEST(InverseKinematics, SingularTargets) {
  // The identity orientation, a rotation by pi about the approach axis and
  // the all-zero configuration's pose (wrist axes aligned).
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  for (Arm arm : kArms) {
    const Isometry3 straight = forwardKinematics(model, ws, arm, ArmJoints::Zero());
    IkResult r = solveIk(model, ws, arm, straight, testConfig());
    EXPECT_TRUE(r.solved()) << armName(arm);

    Isometry3 flipped = forwardKinematics(model, ws, arm, model.neutral(arm));
    flipped.linear() = flipped.linear() * Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    r = solveIk(model, ws, arm, flipped, testConfig());
    EXPECT_TRUE(r.solved()) << armName(arm);

    Isometry3 identity_rot = Isometry3::Identity();
    identity_rot.translation() = Eigen::Vector3d(0.6, arm == Arm::Left ? 0.3 : -0.3, 0.2);
    r = solveIk(model, ws, arm, identity_rot, testConfig());
    EXPECT_TRUE(model.withinLimits(arm, r.q));
    if (r.solved()) expectHonestResiduals(model, ws, arm, identity_rot, r);
  }
}

TEST(InverseKinematics, JointLimitMargin) {
  const RobotModel model = RobotModel::loadDefault();
  for (Arm arm : kArms) {
    const ArmJoints lo = model.lowerLimits(arm), hi = model.upperLimits(arm);
    EXPECT_DOUBLE_EQ(jointLimitMargin(model, arm, 0.5 * (lo + hi)), 0.5);
    EXPECT_DOUBLE_EQ(jointLimitMargin(model, arm, lo), 0.0);
    EXPECT_DOUBLE_EQ(jointLimitMargin(model, arm, hi), 0.0);
    ArmJoints q = 0.5 * (lo + hi);
    q[3] = lo[3] + 0.1 * (hi[3] - lo[3]);
    EXPECT_NEAR(jointLimitMargin(model, arm, q), 0.1, 1e-12);
    q[3] = hi[3] + 1.0;
    EXPECT_DOUBLE_EQ(jointLimitMargin(model, arm, q), 0.0);
    q[3] = std::numeric_limits<double>::quiet_NaN();
    EXPECT_DOUBLE_EQ(jointLimitMargin(model, arm, q), 0.0);
    const double m = jointLimitMargin(model, arm, model.neutral(arm));
    EXPECT_GT(m, 0.0);
    EXPECT_LE(m, 0.5);
  }
}

TEST(IkBenchmark, RunsAndReportsTheTableRegion) {
  std::ostringstream out;
  EXPECT_EQ(runIkBenchmark(50, 3, out), 0);
  const std::string text = out.str();
  EXPECT_NE(text.find("median"), std::string::npos);
  EXPECT_NE(text.find("table"), std::string::npos);
  EXPECT_THROW(runIkBenchmark(0, 3, out), std::invalid_argument);
}

TEST(ReachWithArm, PreGraspAndGraspLieOnOneIkBranch) {
  // Grasp poses of random configurations: the approach from the pre-grasp
  // 0.10 m back interpolates joints, so the two must be on one IK branch.
  // Solving the pre-grasp with random restarts (as before) lands it on
  // another branch for some poses: a wrist turned by about pi.
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  const SelectionConfig cfg;
  std::mt19937_64 rng(77);
  int n = 0, reached = 0, flipped_with_restarts = 0;
  double worst_move = 0;
  for (int i = 0; i < 300; ++i) {
    const Arm arm = kArms[i % 2];
    const Isometry3 T = forwardKinematics(model, ws, arm, randomJoints(model, arm, rng));
    const Isometry3 T_pre = T * Isometry3(Eigen::Translation3d(0, 0, -0.10));
    ++n;
    const IkResult g = solveIk(model, ws, arm, T, cfg.ik);
    if (g.solved()) {
      const IkResult p = solveIk(model, ws, arm, T_pre, cfg.ik, &g.q);
      if (p.solved() && (p.q - g.q).cwiseAbs().maxCoeff() > cfg.max_approach_joint_move) ++flipped_with_restarts;
    }
    const auto sol = reachWithArm(model, ws, arm, T, 0.10, cfg);
    if (!sol) continue;
    ++reached;
    const double move = (sol->q_pregrasp - sol->q_grasp).cwiseAbs().maxCoeff();
    worst_move = std::max(worst_move, move);
    EXPECT_LE(move, cfg.max_approach_joint_move);
    const Isometry3 F_pre = forwardKinematics(model, ws, arm, sol->q_pregrasp);
    const Isometry3 F = forwardKinematics(model, ws, arm, sol->q_grasp);
    EXPECT_LT((F_pre.translation() - T_pre.translation()).norm(), 1e-3);
    EXPECT_LT((F.translation() - T.translation()).norm(), 1e-3);
  }
  std::printf("reachWithArm: %d of %d random poses reached, worst joint move %.2f rad; the pre-grasp by restarts "
              "was on another branch for %d\n", reached, n, worst_move, flipped_with_restarts);
  EXPECT_GE(reached, 0.8 * n);
  EXPECT_GE(flipped_with_restarts, 10);  // the case this guards against is common
}

TEST(CartesianPath, LiftsTheGripperStraightUpWhereOneJointSpaceMoveBows) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  const IkConfig cfg = testConfig();
  // The two grasps the planner chose on Table 2's laptop_000: pinches of the
  // base's side edges, closing axes about 40 degrees off vertical.
  const double kGrasps[2][12] = {{-0.343083, -0.589106, 0.731606, 0.750663,  //
                                  -0.885111, 0.463494, -0.041851, 0.141287,  //
                                  -0.314441, -0.661911, -0.680441, -0.081715},
                                 {-0.976153, -0.054741, 0.210067, 0.606160,  //
                                  0.049634, 0.885770, 0.461464, -0.216544,   //
                                  -0.211332, 0.460886, -0.861930, -0.076676}};
  for (const Arm arm : kArms) {
    const double* g = kGrasps[arm == Arm::Left ? 0 : 1];
    Eigen::Matrix3d R;
    R << g[0], g[1], g[2], g[4], g[5], g[6], g[8], g[9], g[10];
    Isometry3 T = Isometry3::Identity();
    T.linear() = Eigen::Quaterniond(R).normalized().toRotationMatrix();
    T.translation() = Eigen::Vector3d(g[3], g[7], g[11]);
    const IkResult at_grasp = solveIk(model, ws, arm, T, cfg);
    ASSERT_TRUE(at_grasp.solved()) << armName(arm);
    const Eigen::Vector3d up(0, 0, 0.15);

    const CartesianPath path = cartesianPath(model, ws, arm, T, at_grasp.q, up, 0.01, cfg);
    EXPECT_TRUE(path.solved) << armName(arm);
    ASSERT_EQ(path.waypoints.size(), 16u);
    EXPECT_EQ(path.waypoints.front(), at_grasp.q);
    const Isometry3 top = forwardKinematics(model, ws, arm, path.waypoints.back());
    EXPECT_LT((top.translation() - (T.translation() + up)).norm(), cfg.position_tolerance);
    EXPECT_LT(rotationAngle(top.linear(), T.linear()), cfg.orientation_tolerance);
    const double straight = deviationFromLine(model, ws, arm, path.waypoints, T.translation(), T.translation() + up);
    EXPECT_LT(straight, 0.001) << armName(arm);

    // The same ends in one joint-space move: the gripper leaves the line.
    const std::vector<ArmJoints> one_move = {path.waypoints.front(), path.waypoints.back()};
    const double bowed = deviationFromLine(model, ws, arm, one_move, T.translation(), T.translation() + up);
    EXPECT_GT(bowed, 3 * straight) << armName(arm);
    std::printf("%s arm: %.2f mm off the line on IK waypoints 1 cm apart, %.2f mm in one joint-space move\n",
                armName(arm), 1e3 * straight, 1e3 * bowed);
  }
}

TEST(CartesianPath, WaypointsAreFollowedWithAContinuousRate) {
  const std::vector<ArmJoints> w = {ArmJoints::Zero(), ArmJoints::Constant(1.0), ArmJoints::Constant(3.0)};
  EXPECT_EQ(alongWaypoints(w, 0.0).first, w[0]);
  EXPECT_NEAR((alongWaypoints(w, 0.5).first - w[1]).norm(), 0, 1e-12);  // through every waypoint
  EXPECT_NEAR((alongWaypoints(w, 1.0).first - w[2]).norm(), 0, 1e-12);
  EXPECT_NEAR((alongWaypoints(w, 1.5).first - w[2]).norm(), 0, 1e-12);  // clamped
  // Catmull-Rom: the rate at the middle waypoint is (3 - 0) / 2 per segment, 2 segments per unit s, from both sides.
  EXPECT_NEAR(alongWaypoints(w, 0.5 - 1e-9).second[0], 3.0, 1e-6);
  EXPECT_NEAR(alongWaypoints(w, 0.5 + 1e-9).second[0], 3.0, 1e-6);
  EXPECT_NEAR(alongWaypoints(w, 0.25).first[2], 0.4375, 1e-12);
  // The rate is the derivative of the position.
  for (const double s : {0.1, 0.3, 0.6, 0.9}) {
    const double h = 1e-6;
    const ArmJoints numeric = (alongWaypoints(w, s + h).first - alongWaypoints(w, s - h).first) / (2 * h);
    EXPECT_NEAR((numeric - alongWaypoints(w, s).second).norm(), 0, 1e-5) << s;
  }
  // Two waypoints: the straight line in joint space.
  const std::vector<ArmJoints> two = {ArmJoints::Zero(), ArmJoints::Constant(2.0)};
  EXPECT_EQ(alongWaypoints(two, 0.25).first, ArmJoints::Constant(0.5));
  EXPECT_EQ(alongWaypoints(two, 0.7).second, ArmJoints::Constant(2.0));
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  EXPECT_THROW(cartesianPath(model, ws, Arm::Left, Isometry3::Identity(), ArmJoints::Zero(), Eigen::Vector3d::UnitZ(), 0.0,
                             IkConfig()),
               std::invalid_argument);
}

TEST(ReachGrasp, AnArmWhosePathMeetsTheOtherArmAtNeutralDoesNotReach) {
  // kettle_044 of the Table 1 scenes beyond its 30 trials: a grasp on a kettle's handle left of the
  // mid-plane that the right arm reaches (the left one only on another IK branch), its forearm crossing
  // in front of the left arm, which waits at neutral; in the simulator it pushed against the left elbow
  // and stopped 28 cm short.
  const RobotModel model = RobotModel::loadDefault();
  const GripperModel gripper = GripperModel::loadDefault();
  KinematicsWorkspace ws(model);
  const SelectionConfig cfg;
  Isometry3 T = Isometry3::Identity();
  T.matrix() << -0.514620271212842, 0.5364610454339588, 0.668861363205205, 0.5145350400789069,  //
      0.37670158047830893, 0.8422286068857232, -0.38567718756555736, 0.18350147925908603,       //
      -0.7702349613734534, 0.05348383377468366, -0.6355136377787631, 0.00707461254747251,        //
      0, 0, 0, 1;
  const pcl::PointCloud<pcl::PointXYZ> no_scene;
  const ArmCollider links(model, no_scene, cfg.arm_links, &gripper);
  const double pre = gripper.pregraspDistance();
  ASSERT_TRUE(reachWithArm(model, ws, Arm::Right, T, pre, cfg, &links));  // clear of the torso on its own
  std::string why;
  const auto sol = reachGrasp(model, ws, T, pre, cfg, &links, &why);
  EXPECT_FALSE(sol && sol->arm == Arm::Right);
  EXPECT_NE(why.find("right: path: right_lower_forearm against left_upper_elbow (the other arm, at neutral)"),
            std::string::npos)
      << why;
  // Without the arm links checked, the right arm reaches it.
  const auto unchecked = reachGrasp(model, ws, T, pre, cfg);
  ASSERT_TRUE(unchecked);
  EXPECT_EQ(unchecked->arm, Arm::Right);
}
