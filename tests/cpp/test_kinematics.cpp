// The Baxter URDF, the robot model and forward kinematics / Jacobian.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include <urdf_parser/urdf_parser.h>

#include "support/support.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/robot/gripper.hpp"
#include "unidiff/robot/kinematics.hpp"
#include "unidiff/robot/robot_model.hpp"

using namespace unidiff;

// Counts heap allocations while armed, to prove the kinematics' hot calls allocate nothing.
namespace {
std::atomic<bool> g_count_allocations{false};
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (g_count_allocations.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

namespace {

const Arm kArms[] = {Arm::Left, Arm::Right};

std::string readText(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Isometry3 toEigen(const urdf::Pose& p) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

/// T_base_link by walking the URDF's joints from `link` up to the root:
/// product of origin * motion(q) with Eigen only (no KDL). Joints missing
/// from `q` are at 0.
Isometry3 walkUrdf(const urdf::ModelInterface& m, const std::string& link_name,
                   const std::map<std::string, double>& q) {
  Isometry3 T_link = Isometry3::Identity();
  urdf::LinkConstSharedPtr link = m.getLink(link_name);
  EXPECT_TRUE(link) << link_name;
  while (link && link->parent_joint) {
    const urdf::Joint& j = *link->parent_joint;
    const auto it = q.find(j.name);
    const double qj = it == q.end() ? 0.0 : it->second;
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    Isometry3 motion = Isometry3::Identity();
    if (j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS) {
      motion.linear() = Eigen::AngleAxisd(qj, axis.normalized()).toRotationMatrix();
    } else if (j.type == urdf::Joint::PRISMATIC) {
      motion.translation() = qj * axis;
    }
    T_link = toEigen(j.parent_to_joint_origin_transform) * motion * T_link;
    link = m.getLink(j.parent_link_name);
  }
  return T_link;
}

std::map<std::string, double> byName(const RobotModel& model, Arm arm, const ArmJoints& q) {
  std::map<std::string, double> out;
  for (int i = 0; i < kArmJoints; ++i) out[model.jointNames(arm)[i]] = q[i];
  return out;
}

ArmJoints randomJoints(const RobotModel& model, Arm arm, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ArmJoints q;
  for (int i = 0; i < kArmJoints; ++i)
    q[i] = model.lowerLimits(arm)[i] + u(rng) * (model.upperLimits(arm)[i] - model.lowerLimits(arm)[i]);
  return q;
}

double maxAbsDiff(const Isometry3& a, const Isometry3& b) { return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff(); }

/// Rotation vector of R (log map on SO(3)).
Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

}  // namespace

// ---- the URDF itself ---------------------------------------------------------

TEST(BaxterUrdf, ParsesWithUrdfdomAndHasTheFactsNumbers) {
  const std::filesystem::path file = test::sourceDir() / "models" / "baxter" / "baxter.urdf";
  const urdf::ModelInterfaceSharedPtr m = urdf::parseURDFFile(file.string());
  ASSERT_TRUE(m) << file;
  EXPECT_EQ(m->getRoot()->name, "base");
  ASSERT_TRUE(m->getLink("torso"));
  ASSERT_TRUE(m->getLink("torso")->inertial);
  EXPECT_GT(m->getLink("torso")->inertial->mass, 10.0);

  const std::map<std::string, double> masses = {
      {"upper_shoulder", 5.70044}, {"lower_shoulder", 3.22698}, {"upper_elbow", 4.31272},
      {"lower_elbow", 2.07206},    {"upper_forearm", 2.24665},  {"lower_forearm", 1.60979},
      {"wrist", 0.35093},          {"hand", 0.19125},           {"gripper_base", 0.3},
      {"gripper_l_finger", 0.02},  {"gripper_r_finger", 0.02},  {"gripper_l_finger_tip", 0.01},
      {"gripper_r_finger_tip", 0.01}};
  for (const char* side : {"left", "right"}) {
    const std::string p = std::string(side) + "_";
    for (const auto& [suffix, mass] : masses) {
      const urdf::LinkConstSharedPtr link = m->getLink(p + suffix);
      ASSERT_TRUE(link) << p + suffix;
      ASSERT_TRUE(link->inertial) << p + suffix;
      EXPECT_DOUBLE_EQ(link->inertial->mass, mass) << p + suffix;
      ASSERT_TRUE(link->collision && link->visual) << p + suffix;
      EXPECT_EQ(link->collision->geometry->type, link->visual->geometry->type) << p + suffix;
    }
    const urdf::JointConstSharedPtr e1 = m->getJoint(p + "e1");
    ASSERT_TRUE(e1 && e1->limits && e1->dynamics);
    EXPECT_DOUBLE_EQ(e1->limits->lower, -0.05);
    EXPECT_DOUBLE_EQ(e1->limits->upper, 2.618);
    EXPECT_DOUBLE_EQ(e1->dynamics->damping, 0.7);
    const urdf::JointConstSharedPtr w1 = m->getJoint(p + "w1");
    ASSERT_TRUE(w1 && w1->limits);
    EXPECT_DOUBLE_EQ(w1->limits->velocity, 4.0);
    EXPECT_DOUBLE_EQ(w1->limits->effort, 15.0);

    const urdf::JointConstSharedPtr l = m->getJoint(p + "gripper_l_finger_joint");
    const urdf::JointConstSharedPtr r = m->getJoint(p + "gripper_r_finger_joint");
    ASSERT_TRUE(l && r && l->limits && r->limits && r->mimic);
    EXPECT_EQ(l->type, urdf::Joint::PRISMATIC);
    EXPECT_DOUBLE_EQ(l->limits->upper - l->limits->lower, 0.020833);
    EXPECT_DOUBLE_EQ(r->limits->upper - r->limits->lower, 0.020833);
    EXPECT_EQ(r->mimic->joint_name, p + "gripper_l_finger_joint");
    EXPECT_DOUBLE_EQ(r->mimic->multiplier, -1.0);
  }
  // Every inertia tensor is physical: positive and obeying the triangle inequality.
  std::vector<urdf::LinkSharedPtr> links;
  m->getLinks(links);
  for (const urdf::LinkSharedPtr& link : links) {
    if (!link->inertial) continue;
    const urdf::Inertial& in = *link->inertial;
    EXPECT_GT(in.ixx, 0) << link->name;
    EXPECT_GT(in.iyy, 0) << link->name;
    EXPECT_GT(in.izz, 0) << link->name;
    EXPECT_LE(in.ixx, in.iyy + in.izz + 1e-15) << link->name;
    EXPECT_LE(in.iyy, in.ixx + in.izz + 1e-15) << link->name;
    EXPECT_LE(in.izz, in.ixx + in.iyy + 1e-15) << link->name;
  }
}

TEST(BaxterUrdf, PadsAreWidthApartAsInTheGripperFile) {
  const RobotModel model = RobotModel::loadDefault();
  const GripperModel g = GripperModel::loadDefault();
  const urdf::ModelInterface& m = model.urdf();
  for (double q : {0.0, 0.01, 0.020833}) {
    std::map<std::string, double> joints = {{"left_gripper_l_finger_joint", q}, {"left_gripper_r_finger_joint", -q}};
    const Isometry3 T_grasp_base = walkUrdf(m, "left_gripper", joints).inverse();
    const Isometry3 T_l = T_grasp_base * walkUrdf(m, "left_gripper_l_finger_tip", joints);
    const Isometry3 T_r = T_grasp_base * walkUrdf(m, "left_gripper_r_finger_tip", joints);
    // Tip boxes: 0.0065 thick in y, frames at the pad centre-line's outer end.
    const double gap = (T_r.translation().y() - 0.00325) - (T_l.translation().y() + 0.00325);
    EXPECT_NEAR(gap, 0.016 + 2 * q, 1e-12);
    EXPECT_NEAR(T_l.translation().z(), 0.0, 1e-12);  // tips end at the grasp frame's origin plane
  }
  EXPECT_NEAR(0.016, g.widthMin(), 1e-9);
  EXPECT_NEAR(0.016 + 2 * 0.020833, g.widthMax(), 5e-5);  // gripper.json rounds to 0.0577
}

TEST(BaxterUrdf, CommittedFileIsWhatTheGeneratorWrites) {
  test::TempDir dir;
  const std::filesystem::path out = dir / "baxter.urdf";
  const std::string script = (test::sourceDir() / "models" / "baxter" / "make_urdf.py").string();
  const test::RunResult r = test::runProgram("/usr/bin/env", {"python3", script, "--out", out.string()});
  if (r.exit_code == 127) GTEST_SKIP() << "python3 not available";
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(readText(out), readText(test::sourceDir() / "models" / "baxter" / "baxter.urdf"))
      << "models/baxter/baxter.urdf is stale: run python3 models/baxter/make_urdf.py";
}

// ---- RobotModel ----------------------------------------------------------------

TEST(RobotModel, LoadsBothSevenJointChains) {
  const RobotModel model = RobotModel::loadDefault();
  EXPECT_EQ(model.baseLink(), "base");
  for (Arm arm : kArms) {
    const std::string p = std::string(armName(arm)) + "_";
    EXPECT_EQ(model.tipLink(arm), p + "gripper");
    EXPECT_EQ(model.chain(arm).getNrOfJoints(), 7u);
    const std::array<std::string, 7> expected = {p + "s0", p + "s1", p + "e0", p + "e1", p + "w0", p + "w1", p + "w2"};
    EXPECT_EQ(model.jointNames(arm), expected);
    EXPECT_DOUBLE_EQ(model.lowerLimits(arm)[1], -2.147);
    EXPECT_DOUBLE_EQ(model.upperLimits(arm)[3], 2.618);
    EXPECT_TRUE(model.withinLimits(arm, model.neutral(arm)));
  }
  EXPECT_EQ(std::string(armName(Arm::Left)), "left");
  EXPECT_EQ(std::string(armName(Arm::Right)), "right");
  // The KDL tree has one segment per non-root link.
  std::vector<urdf::LinkSharedPtr> links;
  model.urdf().getLinks(links);
  EXPECT_EQ(model.tree().getNrOfSegments(), links.size() - 1);
  // ... carrying the URDF's masses and centres of mass.
  double urdf_mass = 0, kdl_mass = 0;
  for (const urdf::LinkSharedPtr& link : links) urdf_mass += link->inertial ? link->inertial->mass : 0.0;
  for (const auto& [name, element] : model.tree().getSegments()) kdl_mass += element.segment.getInertia().getMass();
  EXPECT_NEAR(kdl_mass, urdf_mass, 1e-9);
  const KDL::Vector cog = model.tree().getSegments().at("left_upper_shoulder").segment.getInertia().getCOG();
  EXPECT_NEAR(cog.z(), 0.1361, 1e-12);
}

TEST(RobotModel, NeutralPosePointsTheGrippersForwardAndDown) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  for (Arm arm : kArms) {
    const Isometry3 T = forwardKinematics(model, ws, arm, model.neutral(arm));
    const Eigen::Vector3d approach = T.linear().col(2);
    EXPECT_LT(approach.z(), -0.5) << armName(arm);  // pointing down
    EXPECT_GT(T.translation().x(), 0.4) << armName(arm);  // in front of the robot
  }
}

TEST(RobotModel, MissingOrBadFileIsAnInputErrorNamingIt) {
  test::TempDir dir;
  const std::filesystem::path missing = dir / "nope.urdf";
  try {
    RobotModel::load(missing);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.input(), missing.string());
  }
  const std::filesystem::path bad = dir / "bad.urdf";
  std::ofstream(bad) << "<robot name='x'><link name='a'/><joint name='j' type='revolute'>";
  try {
    RobotModel::load(bad);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.input(), bad.string());
  }
  // Parses, but is not a Baxter.
  const std::filesystem::path other = dir / "other.urdf";
  std::ofstream(other) << "<robot name='x'><link name='base'/><link name='b'/>"
                          "<joint name='j' type='fixed'><parent link='base'/><child link='b'/></joint></robot>";
  EXPECT_THROW(RobotModel::load(other), InputError);
}

// ---- forward kinematics ----------------------------------------------------------

TEST(Kinematics, ForwardKinematicsEqualsTheUrdfJointProduct) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(7);
  for (Arm arm : kArms) {
    std::vector<ArmJoints> qs = {ArmJoints::Zero(), model.neutral(arm), model.lowerLimits(arm), model.upperLimits(arm)};
    for (int k = 0; k < 200; ++k) qs.push_back(randomJoints(model, arm, rng));
    for (const ArmJoints& q : qs) {
      const Isometry3 fk = forwardKinematics(model, ws, arm, q);
      const Isometry3 walk = walkUrdf(model.urdf(), model.tipLink(arm), byName(model, arm, q));
      ASSERT_LT(maxAbsDiff(fk, walk), 1e-9) << armName(arm) << " q = " << q.transpose();
    }
  }
}

TEST(Kinematics, EndpointIsHandTimesTheGripperFilesGraspFrame) {
  const RobotModel model = RobotModel::loadDefault();
  const GripperModel g = GripperModel::loadDefault();
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(11);
  for (Arm arm : kArms) {
    for (int k = 0; k < 50; ++k) {
      const ArmJoints q = randomJoints(model, arm, rng);
      const Isometry3 T_base_hand =
          walkUrdf(model.urdf(), std::string(armName(arm)) + "_hand", byName(model, arm, q));
      EXPECT_LT(maxAbsDiff(forwardKinematics(model, ws, arm, q), T_base_hand * g.T_hand_grasp()), 1e-9);
    }
  }
}

TEST(Kinematics, ArmsAreMirrorImages) {
  // Baxter is symmetric about the base x-z plane: mirroring q (s0, e0, w0, w2
  // negated) mirrors the endpoint position.
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(3);
  for (int k = 0; k < 20; ++k) {
    ArmJoints q = randomJoints(model, Arm::Left, rng);
    ArmJoints q_mirror = q;
    for (int i : {0, 2, 4, 6}) q_mirror[i] = -q[i];
    const Eigen::Vector3d pl = forwardKinematics(model, ws, Arm::Left, q).translation();
    const Eigen::Vector3d pr = forwardKinematics(model, ws, Arm::Right, q_mirror).translation();
    EXPECT_NEAR(pl.x(), pr.x(), 1e-4);
    EXPECT_NEAR(pl.y(), -pr.y(), 1e-4);
    EXPECT_NEAR(pl.z(), pr.z(), 1e-4);
  }
}

TEST(Kinematics, JacobianMatchesFiniteDifferencesOnSE3) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(5);
  const double h = 1e-6;
  for (Arm arm : kArms) {
    // Singular on purpose: all zeros (shoulder/wrist axes aligned), limits.
    std::vector<ArmJoints> qs = {ArmJoints::Zero(), model.neutral(arm), model.lowerLimits(arm), model.upperLimits(arm)};
    for (int k = 0; k < 30; ++k) qs.push_back(randomJoints(model, arm, rng));
    for (const ArmJoints& q : qs) {
      const ArmJacobian J = jacobian(model, ws, arm, q);
      ArmJacobian J_fd;
      for (int j = 0; j < kArmJoints; ++j) {
        ArmJoints qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const Isometry3 Tp = forwardKinematics(model, ws, arm, qp);
        const Isometry3 Tm = forwardKinematics(model, ws, arm, qm);
        // Mixed twist: endpoint velocity and base-frame angular velocity,
        // the latter from the log of the relative rotation Tp Tm^-1.
        J_fd.col(j).head<3>() = (Tp.translation() - Tm.translation()) / (2 * h);
        J_fd.col(j).tail<3>() = logSO3(Tp.linear() * Tm.linear().transpose()) / (2 * h);
      }
      EXPECT_LT((J - J_fd).cwiseAbs().maxCoeff(), 1e-7) << armName(arm) << " q = " << q.transpose();
    }
  }
}

TEST(Kinematics, FusedKernelEqualsKdl) {
  // forwardKinematicsAndJacobian (one pass, the IK's inner loop) against
  // KDL's FK and Jacobian solvers.
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(13);
  for (Arm arm : kArms) {
    std::vector<ArmJoints> qs = {ArmJoints::Zero(), model.neutral(arm), model.lowerLimits(arm), model.upperLimits(arm)};
    for (int k = 0; k < 200; ++k) qs.push_back(randomJoints(model, arm, rng));
    for (const ArmJoints& q : qs) {
      Isometry3 T;
      ArmJacobian J;
      forwardKinematicsAndJacobian(model, ws, arm, q, T, J);
      EXPECT_LT(maxAbsDiff(T, forwardKinematics(model, ws, arm, q)), 1e-12);
      EXPECT_LT((J - jacobian(model, ws, arm, q)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(Kinematics, GeneralJointAxesAgreeToo) {
  // Baxter's joints all turn about local z (the kernel's fast path). A
  // synthetic 7-joint robot with x, y, -z and oblique, unnormalised axes
  // checks the general path of the kernel and the KDL tree built from the URDF.
  const char* axes[] = {"1 0 0", "0 1 0", "0 0 1", "0 -1 0", "1 1 0", "0 0 -1", "1 0 2"};
  std::ostringstream u;
  u << "<robot name='synthetic'><link name='base'/>";
  for (const char* side : {"left", "right"}) {
    const std::string p = std::string(side) + "_";
    const char* names[] = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};
    u << "<link name='" << p << "mount'/><joint name='" << p << "mount' type='fixed'><parent link='base'/>"
      << "<child link='" << p << "mount'/><origin xyz='0.1 " << (p == "left_" ? 0.2 : -0.2) << " 0.3' rpy='0.1 0.2 0.3'/></joint>";
    std::string parent = p + "mount";
    for (int i = 0; i < 7; ++i) {
      const std::string child = p + "l" + std::to_string(i);
      u << "<link name='" << child << "'/><joint name='" << p << names[i] << "' type='revolute'><parent link='" << parent
        << "'/><child link='" << child << "'/><origin xyz='0.05 0.01 " << 0.1 + 0.01 * i << "' rpy='" << 0.3 * i
        << " -0.2 " << 0.1 * i << "'/><axis xyz='" << axes[i] << "'/><limit lower='-2' upper='2' effort='1' velocity='1'/></joint>";
      parent = child;
    }
    u << "<link name='" << p << "gripper'/><joint name='" << p << "tip' type='fixed'><parent link='" << parent
      << "'/><child link='" << p << "gripper'/><origin xyz='0 0 0.15' rpy='0 0.5 0'/></joint>";
  }
  u << "</robot>";
  test::TempDir dir;
  const std::filesystem::path file = dir / "synthetic.urdf";
  std::ofstream(file) << u.str();
  const RobotModel model = RobotModel::load(file);
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(21);
  for (Arm arm : kArms) {
    for (int k = 0; k < 50; ++k) {
      const ArmJoints q = randomJoints(model, arm, rng);
      Isometry3 T;
      ArmJacobian J;
      forwardKinematicsAndJacobian(model, ws, arm, q, T, J);
      const Isometry3 walk = walkUrdf(model.urdf(), model.tipLink(arm), byName(model, arm, q));
      EXPECT_LT(maxAbsDiff(forwardKinematics(model, ws, arm, q), walk), 1e-12);
      EXPECT_LT(maxAbsDiff(T, walk), 1e-12);
      EXPECT_LT((J - jacobian(model, ws, arm, q)).cwiseAbs().maxCoeff(), 1e-12);
    }
  }
}

TEST(Kinematics, HotCallsAllocateNothing) {
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  std::mt19937_64 rng(1);
  const ArmJoints q = randomJoints(model, Arm::Right, rng);
  Isometry3 T;
  ArmJacobian J;
  double sink = 0;
  // The counter counts.
  g_allocations = 0;
  g_count_allocations = true;
  { std::vector<double> v(10); sink += v[0]; }
  g_count_allocations = false;
  ASSERT_EQ(g_allocations.load(), 1);

  g_allocations = 0;
  g_count_allocations = true;
  for (int k = 0; k < 100; ++k) {
    sink += forwardKinematics(model, ws, Arm::Right, q).translation().x();
    sink += jacobian(model, ws, Arm::Right, q)(0, 0);
    forwardKinematicsAndJacobian(model, ws, Arm::Left, q, T, J);
    sink += T.translation().y() + J(1, 1);
  }
  g_count_allocations = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(Kinematics, WorkspaceOfAnotherModelIsRefused) {
  const RobotModel a = RobotModel::loadDefault();
  const RobotModel b = RobotModel::loadDefault();
  const RobotModel a_copy = a;
  KinematicsWorkspace ws(a);
  EXPECT_TRUE(ws.belongsTo(a_copy));
  EXPECT_FALSE(ws.belongsTo(b));
  EXPECT_THROW(forwardKinematics(b, ws, Arm::Left, ArmJoints::Zero()), std::invalid_argument);
  EXPECT_NO_THROW(forwardKinematics(a_copy, ws, Arm::Left, ArmJoints::Zero()));
}
