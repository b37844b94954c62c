// The Bullet simulation: the Baxter multibody against KDL, its servos, and
// grasp executions on hand-made scenes and through unidiff_sim.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>

#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Dynamics/btRigidBody.h>

#include "support/support.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/sim/scene_bodies.hpp"

#include "unidiff/common/paths.hpp"
#include "unidiff/robot/inverse_kinematics.hpp"
#include "unidiff/robot/kinematics.hpp"
#include "unidiff/selection/single_arm.hpp"
#include "unidiff/sim/baxter_multibody.hpp"
#include "unidiff/sim/grasp_execution.hpp"
#include "unidiff/sim/sim_world.hpp"

using namespace unidiff;

namespace {

struct Robot {
  RobotModel model = RobotModel::loadDefault();
  GripperModel gripper = GripperModel::loadDefault();
};

// ---- a hand-made scene: a closed box "mug body" 8 x 8 x 10 cm with a bar
// handle on its +y side (two standoffs and a vertical bar around a
// 2.5 x 3 cm hole), on a table in reach of the left arm.
constexpr double kTableZ = -0.15;
const Eigen::Vector3d kMugAt(0.65, 0.2, kTableZ);  // centre of the body's bottom face

struct Box {
  Eigen::Vector3d lo, hi;  // relative to kMugAt
};
const std::vector<Box> kMugBoxes = {
    {{-0.04, -0.04, 0.0}, {0.04, 0.04, 0.10}},       // body
    {{-0.0075, 0.04, 0.02}, {0.0075, 0.065, 0.035}},  // lower standoff
    {{-0.0075, 0.04, 0.065}, {0.0075, 0.065, 0.08}},  // upper standoff
    {{-0.0075, 0.065, 0.02}, {0.0075, 0.08, 0.08}},   // bar
};
/// A point in the middle of the handle's hole, and one inside the bar.
const Eigen::Vector3d kHoleCentre = kMugAt + Eigen::Vector3d(0, 0.0525, 0.05);
const Eigen::Vector3d kBarCentre = kMugAt + Eigen::Vector3d(0, 0.0725, 0.05);

/// A triangle mesh (outward faces) as an ASCII PLY.
void writePly(const std::filesystem::path& file, const std::vector<Eigen::Vector3d>& vertices,
              const std::vector<std::array<int, 3>>& triangles) {
  std::ofstream out(file);
  out << "ply\nformat ascii 1.0\nelement vertex " << vertices.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << triangles.size()
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const Eigen::Vector3d& v : vertices) out << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : triangles) out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
}

/// The boxes as one triangle mesh (outward faces; the boxes touch, so the
/// enclosed volume is the sum of theirs), written as an ASCII PLY.
void writeBoxesPly(const std::filesystem::path& file, const std::vector<Box>& boxes, const Eigen::Vector3d& at) {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  // Corner k has +x for bit 0, +y for bit 1, +z for bit 2; faces counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const Box& b : boxes) {
    const int o = static_cast<int>(vertices.size());
    for (int k = 0; k < 8; ++k)
      vertices.push_back(at + Eigen::Vector3d(k & 1 ? b.hi.x() : b.lo.x(), k & 2 ? b.hi.y() : b.lo.y(), k & 4 ? b.hi.z() : b.lo.z()));
    for (const auto& q : quads) {
      triangles.push_back({o + q[0], o + q[1], o + q[2]});
      triangles.push_back({o + q[0], o + q[2], o + q[3]});
    }
  }
  writePly(file, vertices, triangles);
}

void writeZeroLabels(const std::filesystem::path& file, std::size_t n) {
  std::string header = "{'descr': '<i4', 'fortran_order': False, 'shape': (" + std::to_string(n) + ",), }";
  header.append(63 - (10 + header.size()) % 64, ' ');
  header += '\n';
  std::ofstream out(file, std::ios::binary);
  out << "\x93NUMPY" << '\x01' << '\x00';
  const auto len = static_cast<std::uint16_t>(header.size());
  out.put(static_cast<char>(len & 0xff)).put(static_cast<char>(len >> 8)) << header;
  const std::vector<std::int32_t> zeros(n, 0);
  out.write(reinterpret_cast<const char*>(zeros.data()), static_cast<std::streamsize>(n * sizeof(std::int32_t)));
}

/// DIR/gt/gt.json with the table and DIR/gt/object_00.ply (of `faces` triangles, all part 0) as the target of `category`.
void writeSceneTruth(const std::filesystem::path& dir, std::size_t faces, const std::string& category) {
  writeZeroLabels(dir / "gt" / "object_00_parts.npy", faces);
  const Camera cam = loadRigCamera();
  const Json gt = {
      {"type", "unidiffgrasp.scene_gt"},
      {"version", 1},
      {"table", {{"top_z", kTableZ}, {"centre_xy", {0.72, 0.0}}, {"size_xy", {0.9, 1.4}}, {"thickness", 0.04}}},
      {"camera", cameraToJson(cam)},
      {"objects",
       {{{"role", "target"}, {"category", category}, {"mesh", "object_00.ply"}, {"mesh_frame", "base"},
         {"face_parts", "object_00_parts.npy"}}}}};
  writeJsonFileAtomic(dir / "gt" / "gt.json", gt);
}

/// DIR/gt/gt.json with the table and `boxes` (relative to `at`) as the target of `category`.
void writeBoxScene(const std::filesystem::path& dir, const std::vector<Box>& boxes, const Eigen::Vector3d& at,
                   const std::string& category) {
  std::filesystem::create_directories(dir / "gt");
  writeBoxesPly(dir / "gt" / "object_00.ply", boxes, at);
  writeSceneTruth(dir, 12 * boxes.size(), category);
}

/// A screwdriver handle's convex hull: a round rod (a 32-gon prism, radius 15 mm, 10 cm long) lying along
/// base y on the table at `at`.
void writeRodScene(const std::filesystem::path& dir, const Eigen::Vector3d& at) {
  std::filesystem::create_directories(dir / "gt");
  constexpr int n = 32;
  const double r = 0.015, half = 0.05;
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    for (double y : {-half, half}) v.push_back(at + Eigen::Vector3d(r * std::cos(a), y, r + r * std::sin(a)));
  }
  for (int i = 0; i < n; ++i) {
    const int a0 = 2 * i, a1 = 2 * i + 1, b0 = 2 * ((i + 1) % n), b1 = b0 + 1;  // -y and +y ends of two edges
    t.push_back({a0, b1, b0});
    t.push_back({a0, a1, b1});
    if (i > 0 && i < n - 1) {  // the end caps as fans from vertex 0 (-y) and 1 (+y)
      t.push_back({0, 2 * i, 2 * (i + 1)});
      t.push_back({1, 2 * (i + 1) + 1, 2 * i + 1});
    }
  }
  writePly(dir / "gt" / "object_00.ply", v, t);
  writeSceneTruth(dir, t.size(), "screwdriver");
}

/// The table and the box mug as the target.
void writeMugScene(const std::filesystem::path& dir) { writeBoxScene(dir, kMugBoxes, kMugAt, "mug"); }

void stepFor(SimWorld& world, BaxterMultiBody& baxter, double seconds) {
  const long steps = std::lround(seconds / world.config().time_step);
  for (long i = 0; i < steps; ++i) {
    baxter.applyGravityCompensation();
    world.step();
  }
}

}  // namespace

TEST(SimBaxter, EndpointMatchesKdlWhileHoldingJointTargets) {
  const Robot r;
  KinematicsWorkspace ws(r.model);
  SimWorld world{SimConfig()};
  BaxterMultiBody baxter(world, r.model, r.gripper);
  for (const Arm arm : {Arm::Left, Arm::Right}) {
    const ArmJoints lo = r.model.lowerLimits(arm), hi = r.model.upperLimits(arm);
    for (const double t : {0.3, 0.5, 0.7}) {
      ArmJoints q = lo + t * (hi - lo);
      q[1] = r.model.neutral(arm)[1];  // keep the hand out of the torso
      baxter.resetArm(arm, q);
      stepFor(world, baxter, 0.5);
      const Isometry3 sim = baxter.linkPose(r.model.tipLink(arm));
      const Isometry3 kdl = forwardKinematics(r.model, ws, arm, q);
      EXPECT_LT((sim.translation() - kdl.translation()).norm(), 0.003) << armName(arm) << " t " << t;
      EXPECT_LT(rotationAngle(sim.linear(), kdl.linear()), 0.02) << armName(arm) << " t " << t;
    }
  }
}

TEST(SimBaxter, HoldsTheNeutralPoseAgainstGravity) {
  const Robot r;
  SimWorld world{SimConfig()};
  BaxterMultiBody baxter(world, r.model, r.gripper);
  stepFor(world, baxter, 2.0);
  for (const Arm arm : {Arm::Left, Arm::Right}) {
    const ArmJoints err = baxter.armJoints(arm) - r.model.neutral(arm);
    EXPECT_LT(err.cwiseAbs().maxCoeff(), 0.01) << armName(arm) << ": " << err.transpose();
    EXPECT_NEAR(baxter.gripperWidth(arm), r.gripper.widthMax(), 1e-3);
  }
}

TEST(SimBaxter, AnArmReachesAPoseWhereItsUrdfCylindersOverlapTheirGrandparent) {
  // A planned pre-grasp of a bottle (shoulder raised, elbow bent): the upper
  // elbow's and the upper shoulder's URDF cylinders overlap there, which
  // stopped the arm 0.24 m short while links collided with their grandparents.
  const Robot r;
  SimWorld world{SimConfig()};
  BaxterMultiBody baxter(world, r.model, r.gripper);
  ArmJoints goal;
  goal << -0.2867, 0.7562, -0.7956, 1.8825, -1.8846, 1.6067, 1.3183;
  const ArmJoints start = r.model.neutral(Arm::Left);
  const long steps = std::lround(2.0 / world.config().time_step);
  for (long i = 1; i <= steps; ++i) {
    const double s = static_cast<double>(i) / static_cast<double>(steps);
    baxter.setArmTarget(Arm::Left, start + s * (goal - start), (goal - start) / 2.0);
    baxter.applyGravityCompensation();
    world.step();
  }
  baxter.setArmTarget(Arm::Left, goal, ArmJoints::Zero());
  stepFor(world, baxter, 0.5);
  const ArmJoints err = baxter.armJoints(Arm::Left) - goal;
  std::string touching;
  for (const auto& [a, b] : world.touchingPairs(0.001)) touching += baxter.linkName(a) + "|" + baxter.linkName(b) + " ";
  EXPECT_LT(err.cwiseAbs().maxCoeff(), 0.01) << err.transpose() << "; touching: " << touching;
}

TEST(SimScene, AShellWeighsItsWallNotItsVolume) {
  // A closed 10 cm cube as a 1 mm steel shell: 7900 x 0.001 x 0.06 m^2 = 0.474 kg (solid at 400 kg/m^3: 0.4 kg),
  // its inertia that of six square sheets, 5/18 m L^2 about each axis (a solid cube's: m L^2 / 6).
  test::TempDir dir;
  const double L = 0.1;
  writeBoxScene(dir.path(), {Box{Eigen::Vector3d::Zero(), Eigen::Vector3d::Constant(L)}}, Eigen::Vector3d(0.7, 0, kTableZ), "kettle");
  const auto gt_file = dir.path() / "gt" / "gt.json";
  Json gt = readJsonFile(gt_file);
  gt["objects"][0]["shell"] = {{"wall", 0.001}, {"density", 7900.0}};
  writeJsonFileAtomic(gt_file, gt);
  const SceneTruth truth = loadSceneTruth(dir.path());
  ASSERT_TRUE(truth.objects[0].shell.has_value());
  const MeshMassProperties mp = shellMassProperties(truth.objects[0].mesh.vertices, truth.objects[0].mesh.triangles, 0.001, "cube");
  // (The PLY holds float coordinates: a few parts in 10^7.)
  EXPECT_NEAR(mp.volume, 0.001 * 6 * L * L, 1e-6 * mp.volume);
  EXPECT_LT((mp.centroid - Eigen::Vector3d(0.7, 0, kTableZ) - Eigen::Vector3d::Constant(L / 2)).norm(), 1e-6);
  const Eigen::Matrix3d sheets = Eigen::Matrix3d::Identity() * 5.0 / 18 * mp.volume * L * L;
  EXPECT_LT((mp.inertia - sheets).norm(), 1e-5 * sheets.norm());

  SimWorld world{SimConfig()};
  const SceneBodies scene(world, truth, 0.8);
  EXPECT_NEAR(scene.objects()[0].mass, 7900 * 0.001 * 6 * L * L, 1e-6);

  gt["objects"][0]["shell"]["wall"] = 0.0;
  writeJsonFileAtomic(gt_file, gt);
  try {
    loadSceneTruth(dir.path());
    ADD_FAILURE() << "a shell without a wall loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("shell"), std::string::npos) << e.what();
  }
}

TEST(SimScene, ARoundHandleSetRollingStopsWithinACentimetre) {
  // Rolling at 4.5 cm/s (3 rad/s): with no rolling resistance it rolls on;
  // with the table's 0.5 mm it stops within a few millimetres.
  test::TempDir dir;
  writeRodScene(dir.path(), Eigen::Vector3d(0.7, 0.0, kTableZ));
  const SceneTruth truth = loadSceneTruth(dir.path());
  auto rolled = [&](double rolling_friction) {
    SimConfig cfg;
    cfg.table_rolling_friction = rolling_friction;
    SimWorld world{cfg};
    const SceneBodies scene(world, truth, 0.8);
    btRigidBody* rod = scene.objects()[0].body;
    const btVector3 start = rod->getCenterOfMassPosition();
    rod->setAngularVelocity(btVector3(0, 3, 0));
    rod->setLinearVelocity(btVector3(static_cast<btScalar>(3 * 0.015), 0, 0));
    for (int i = 0; i < 500; ++i) world.step();  // 1 s
    return static_cast<double>((rod->getCenterOfMassPosition() - start).length());
  };
  EXPECT_GT(rolled(0.0), 0.03);
  EXPECT_LT(rolled(SimConfig{}.table_rolling_friction), 0.01);
}

TEST(SimScene, BoxMugHasItsVolumeMassAndAnOpenHandle) {
  test::TempDir dir;
  writeMugScene(dir.path());
  const SceneTruth truth = loadSceneTruth(dir.path());
  const MeshMassProperties mp = meshMassProperties(truth.objects[0].mesh.vertices, truth.objects[0].mesh.triangles, "mug");
  const double volume = 0.08 * 0.08 * 0.10 + 2 * 0.015 * 0.025 * 0.015 + 0.015 * 0.015 * 0.06;
  EXPECT_NEAR(mp.volume, volume, 1e-9);

  SimWorld world{SimConfig()};
  const SceneBodies scene(world, truth, 0.8);
  const SceneBodies::Object& mug = scene.objects()[0];
  EXPECT_NEAR(mug.mass, world.config().object_density * volume, 1e-6);
  EXPECT_GE(mug.pieces, 3u);
  // A 3 mm ball in the hole touches nothing; one inside the bar collides.
  auto touches = [&](const Eigen::Vector3d& p) {
    btSphereShape ball(0.003f);
    btCollisionObject probe;
    probe.setCollisionShape(&ball);
    probe.setWorldTransform(btTransform(btQuaternion::getIdentity(), btVector3(static_cast<btScalar>(p.x()), static_cast<btScalar>(p.y()), static_cast<btScalar>(p.z()))));
    struct Count : btCollisionWorld::ContactResultCallback {
      int n = 0;
      btScalar addSingleResult(btManifoldPoint& cp, const btCollisionObjectWrapper*, int, int, const btCollisionObjectWrapper*, int, int) override {
        if (cp.getDistance() <= 0) ++n;
        return 0;
      }
    } count;
    world.dynamics().contactPairTest(&probe, mug.body, count);
    return count.n > 0;
  };
  EXPECT_FALSE(touches(kHoleCentre)) << "the handle's hole is filled by " << mug.pieces << " hulls";
  EXPECT_TRUE(touches(kBarCentre));
}

namespace {

/// A top-down grasp by `arm`, fingers closing along base x, fingertips 3 cm
/// below `top`, expecting the pads `width` apart. Joints by the planner's reachWithArm.
ArmGrasp topDownGrasp(const Robot& r, Arm arm, const Eigen::Vector3d& top, double width) {
  KinematicsWorkspace ws(r.model);
  ArmGrasp g;
  g.arm = arm;
  g.T_base_grasp.linear() << 0, 1, 0,  //
      1, 0, 0,                         //
      0, 0, -1;                        // x = base y, y = base x (closing), z = down (approach)
  g.T_base_grasp.translation() = top - Eigen::Vector3d(0, 0, 0.03);
  g.width = width;
  g.open_width = r.gripper.widthMax();
  const auto reached = reachWithArm(r.model, ws, arm, g.T_base_grasp, r.gripper.pregraspDistance(), SelectionConfig());
  EXPECT_TRUE(reached.has_value()) << armName(arm);
  if (reached) {
    g.grasp = reached->q_grasp;
    g.pregrasp = reached->q_pregrasp;
  }
  return g;
}

/// The left arm's top-down grasp of the box mug's 1.5 cm bar handle, fingertips
/// 3 cm above the table; shifted by `offset` (base frame).
GraspPlan handleGrasp(const Robot& r, const Eigen::Vector3d& offset) {
  return GraspPlan{false, {topDownGrasp(r, Arm::Left, kMugAt + Eigen::Vector3d(0, 0.0725, 0.06) + offset, 0.015)}};
}

/// Executes the handle grasp shifted by `offset` on the box mug scene.
SimOutcome executeOnBoxMug(const Eigen::Vector3d& offset) {
  const Robot r;
  test::TempDir dir;
  writeMugScene(dir.path());
  const SceneTruth truth = loadSceneTruth(dir.path());
  GraspSimulation sim(truth, r.model, r.gripper, SimConfig());
  return sim.execute(handleGrasp(r, offset));
}

}  // namespace

TEST(SimExecution, HandleGraspLiftsTheBoxMug) {
  const SimOutcome out = executeOnBoxMug(Eigen::Vector3d::Zero());
  EXPECT_TRUE(out.success) << toJson(out).dump();
  EXPECT_GE(out.lift_height, 0.10);
  EXPECT_LE(out.lift_height, 0.16);
  ASSERT_EQ(out.contacts.size(), 1u);
  EXPECT_GT(out.contacts[0].pos_y, 0);
  EXPECT_GT(out.contacts[0].neg_y, 0);
  // Held through the close and the lift. In the hold a finger's contact points may drop to none for a
  // step and come back: at the solver's margin, 100 iterations do and 99 or 101 do not, or the other way
  // round with the table's rolling friction off.
  EXPECT_TRUE(out.lost_in.empty() || out.lost_in == "hold") << out.lost_in;
  EXPECT_TRUE(out.lift_ik_solved);
  EXPECT_LT(out.lift_deviation, 0.001);  // straight up, on IK waypoints
  EXPECT_TRUE(out.via_ik_solved);
  EXPECT_TRUE(out.approach_contacts.empty()) << toJson(out).dump();  // nothing but air around the open gripper
  // settle, via, pre-grasp, approach, close, lift, hold
  EXPECT_NEAR(out.sim_seconds, 0.3 + 1.5 + 1.0 + 1.0 + 0.8 + 1.5 + 2.0, 0.01);
}

TEST(SimExecution, TheSameGraspBesideTheMugLiftsNothing) {
  const SimOutcome out = executeOnBoxMug(Eigen::Vector3d(0, 0.10, 0));
  EXPECT_FALSE(out.success);
  EXPECT_LT(std::abs(out.lift_height), 0.01);
  EXPECT_EQ(out.lost_in, "close");
}

TEST(SimExecution, BothArmsLiftABarTogetherOnStraightLines) {
  // A bar 3 cm thick, 8 cm tall and 44 cm long across the robot's front (0.42 kg), each end in one gripper.
  const Robot r;
  test::TempDir dir;
  const Eigen::Vector3d at(0.65, 0.0, kTableZ);
  writeBoxScene(dir.path(), {{{-0.015, -0.22, 0.0}, {0.015, 0.22, 0.08}}}, at, "keyboard");
  const SceneTruth truth = loadSceneTruth(dir.path());
  const GraspPlan plan{true, {topDownGrasp(r, Arm::Left, at + Eigen::Vector3d(0, 0.17, 0.08), 0.03),
                              topDownGrasp(r, Arm::Right, at + Eigen::Vector3d(0, -0.17, 0.08), 0.03)}};
  GraspSimulation sim(truth, r.model, r.gripper, SimConfig());
  const SimOutcome out = sim.execute(plan);
  EXPECT_TRUE(out.success) << toJson(out).dump();
  EXPECT_GE(out.lift_height, 0.14);
  ASSERT_EQ(out.contacts.size(), 2u);
  for (const FingerContacts& c : out.contacts) {
    EXPECT_GT(c.pos_y, 0) << armName(c.arm);
    EXPECT_GT(c.neg_y, 0) << armName(c.arm);
  }
  EXPECT_TRUE(out.lost_in.empty()) << out.lost_in;
  EXPECT_TRUE(out.lift_ik_solved);
  EXPECT_LT(out.lift_deviation, 0.001);  // both grippers straight up, so the bar is not wrenched between them
}

TEST(SimExecution, AHandOffItsObjectFollowsItsFingersAsTheyClose) {
  // A block 24 mm thick, too heavy for a finger to push (9.2 kg on a table with friction 1; one of
  // 3.7 kg the finger's 20 N did push), gripped 10 mm off its middle along the closing axis: the -y
  // finger meets the block 22 mm from the grasp frame's origin, and the +y finger closes to 8 mm on the
  // other side, 6 mm short of the block's near face. Baxter's fingers are coupled and its arm yields,
  // so the hand moves until both fingers press; a hand that holds still leaves the +y finger on nothing.
  const Robot r;
  test::TempDir dir;
  const Eigen::Vector3d at(0.65, 0.2, kTableZ);
  writeBoxScene(dir.path(), {{{-0.012, -0.04, 0.0}, {0.012, 0.04, 0.08}}}, at, "mug");
  const SceneTruth truth = loadSceneTruth(dir.path());
  const GraspPlan plan{false, {topDownGrasp(r, Arm::Left, at + Eigen::Vector3d(0.010, 0, 0.08), 0.03)}};
  auto run = [&](double follow) {
    SimConfig cfg;
    cfg.object_density = 60000;
    cfg.table_object_friction = 1.0;
    cfg.close_follow_max = follow;
    return GraspSimulation(truth, r.model, r.gripper, cfg).execute(plan);
  };
  const SimOutcome follows = run(SimConfig().close_follow_max), holds = run(0.0);
  EXPECT_NEAR(follows.target_mass, 9.2, 0.1);
  ASSERT_EQ(follows.contacts.size(), 1u);
  EXPECT_NE(follows.lost_in, "close") << toJson(follows).dump();  // both fingers press after the close
  EXPECT_GT(follows.close_hand_shift, 0.002);
  EXPECT_LE(follows.close_hand_shift, SimConfig().close_follow_max);
  EXPECT_LT(follows.contacts[0].width, 0.026);  // the fingers closed on the block's 24 mm, not past it
  EXPECT_EQ(holds.close_hand_shift, 0.0);
  EXPECT_EQ(holds.lost_in, "close") << toJson(holds).dump();
  EXPECT_EQ(holds.contacts[0].pos_y, 0);
}

TEST(SimCli, MissingResultFileIsOneLineAndNonZero) {
  test::TempDir dir;
  writeMugScene(dir.path());
  const test::RunResult r = test::runProgram(UNIDIFF_SIM_EXE, {"--scene", dir.path().string(), "--result",
                                                                (dir / "missing.json").string(), "--out", (dir / "o.json").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("missing.json"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.json"));
}

TEST(SimCli, NoGraspResultIsOneLineAndNonZero) {
  test::TempDir dir;
  writeMugScene(dir.path());
  writeJsonFileAtomic(dir / "r.json", Json{{"type", "unidiffgrasp.result"}, {"version", 1}, {"mode", "single"},
                                           {"status", "no_grasp"}, {"reason", "nothing collision-free"}, {"grasps", Json::array()}});
  const test::RunResult r = test::runProgram(UNIDIFF_SIM_EXE, {"--scene", dir.path().string(), "--result", (dir / "r.json").string(),
                                                                "--out", (dir / "o.json").string()});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("no_grasp"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.json"));
}

TEST(SimCli, ExecutesAResultFileAndWritesTheOutcome) {
  const Robot r;
  test::TempDir dir;
  writeMugScene(dir.path());
  const ArmGrasp g = handleGrasp(r, Eigen::Vector3d::Zero()).grasps[0];
  Json joints, pre;
  for (int k = 0; k < kArmJoints; ++k) {
    joints[r.model.jointNames(g.arm)[static_cast<std::size_t>(k)]] = g.grasp[k];
    pre[r.model.jointNames(g.arm)[static_cast<std::size_t>(k)]] = g.pregrasp[k];
  }
  const Json grasp = {{"arm", "left"}, {"T_base_grasp", matrix4ToJson(g.T_base_grasp.matrix())}, {"width", g.width},
                      {"open_width", g.open_width}, {"joint_positions", joints}, {"pregrasp_joint_positions", pre}};
  writeJsonFileAtomic(dir / "r.json", Json{{"type", "unidiffgrasp.result"}, {"version", 1}, {"mode", "single"},
                                           {"status", "ok"}, {"grasps", {grasp}}});
  const test::RunResult run = test::runProgram(UNIDIFF_SIM_EXE, {"--scene", dir.path().string(), "--result",
                                                                  (dir / "r.json").string(), "--out", (dir / "o.json").string()});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Json o = readJsonFile(dir / "o.json");
  EXPECT_EQ(o["type"], "unidiffgrasp.sim_outcome");
  EXPECT_EQ(o["version"], 1);
  EXPECT_TRUE(o["success"].get<bool>()) << o.dump();
  EXPECT_NE(run.out.find("success"), std::string::npos) << run.out;
  EXPECT_EQ(o["steps"].get<long>(), std::lround(o["sim_seconds"].get<double>() / SimConfig().time_step));

  // The convergence study's knobs: a coarser step takes fewer steps, and the same grasp still lifts the mug.
  const test::RunResult coarse = test::runProgram(
      UNIDIFF_SIM_EXE, {"--scene", dir.path().string(), "--result", (dir / "r.json").string(), "--out",
                        (dir / "c.json").string(), "--time-step", "0.004", "--solver-iterations", "60", "--quiet"});
  ASSERT_EQ(coarse.exit_code, 0) << coarse.err;
  const Json c = readJsonFile(dir / "c.json");
  EXPECT_EQ(c["steps"].get<long>(), std::lround(c["sim_seconds"].get<double>() / 0.004));
  EXPECT_TRUE(c["success"].get<bool>()) << c.dump();
  const test::RunResult bad = test::runProgram(
      UNIDIFF_SIM_EXE, {"--scene", dir.path().string(), "--result", (dir / "r.json").string(), "--time-step", "0"});
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.err.find("--time-step"), std::string::npos) << bad.err;
}

TEST(SimExecution, IsDeterministic) {
  const Robot r;
  test::TempDir dir;
  writeMugScene(dir.path());
  const SceneTruth truth = loadSceneTruth(dir.path());
  const GraspPlan plan = handleGrasp(r, Eigen::Vector3d::Zero());
  GraspSimulation a(truth, r.model, r.gripper, SimConfig());
  GraspSimulation b(truth, r.model, r.gripper, SimConfig());
  const SimOutcome oa = a.execute(plan), ob = b.execute(plan);
  EXPECT_EQ(oa.lift_height, ob.lift_height);
  EXPECT_EQ(oa.contacts[0].pos_y, ob.contacts[0].pos_y);
  EXPECT_EQ(oa.contacts[0].width, ob.contacts[0].width);
}
