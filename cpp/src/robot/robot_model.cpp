#include "unidiff/robot/robot_model.hpp"

#include <Eigen/Geometry>

#include <cmath>
#include <fstream>
#include <sstream>

#include <kdl/frames.hpp>
#include <kdl/rigidbodyinertia.hpp>
#include <kdl/rotationalinertia.hpp>
#include <kdl/segment.hpp>
#include <urdf_parser/urdf_parser.h>

#include "unidiff/common/error.hpp"
#include "unidiff/common/paths.hpp"

namespace unidiff {

struct RobotModel::Data {
  std::filesystem::path path;
  std::shared_ptr<const urdf::ModelInterface> urdf;
  KDL::Tree tree;
  std::string base_link = "base";
  std::array<std::string, 2> tip_link;
  std::array<KDL::Chain, 2> chain;
  std::array<std::array<std::string, kArmJoints>, 2> joint_names;
  std::array<ArmJoints, 2> lower, upper, neutral;
};

namespace {

int armIndex(Arm arm) { return arm == Arm::Left ? 0 : 1; }

KDL::Vector toKdl(const urdf::Vector3& v) { return KDL::Vector(v.x, v.y, v.z); }

KDL::Frame toKdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    toKdl(p.position));
}

KDL::Joint toKdlJoint(const urdf::Joint& j, const std::string& input) {
  const KDL::Frame F_parent_joint = toKdl(j.parent_to_joint_origin_transform);
  switch (j.type) {
    case urdf::Joint::FIXED:
      return KDL::Joint(j.name, KDL::Joint::Fixed);
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Joint(j.name, F_parent_joint.p, F_parent_joint.M * toKdl(j.axis), KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC:
      return KDL::Joint(j.name, F_parent_joint.p, F_parent_joint.M * toKdl(j.axis), KDL::Joint::TransAxis);
    default:
      throw InputError(input, "joint '" + j.name + "' is floating or planar, which the kinematics does not support");
  }
}

KDL::RigidBodyInertia toKdlInertia(const urdf::Link& link) {
  if (!link.inertial) return KDL::RigidBodyInertia::Zero();
  const urdf::Inertial& in = *link.inertial;
  const KDL::Frame F_link_com = toKdl(in.origin);
  // URDF gives the inertia about the centre of mass in the inertial frame;
  // KDL wants it about the link origin, expressed in the link frame.
  const KDL::RigidBodyInertia I_com(in.mass, KDL::Vector::Zero(),
                                    KDL::RotationalInertia(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz));
  return F_link_com * I_com;
}

void addChildren(const urdf::Link& parent, KDL::Tree& tree, const std::string& input) {
  for (const urdf::LinkSharedPtr& child : parent.child_links) {
    const urdf::Joint& j = *child->parent_joint;
    const KDL::Segment seg(child->name, toKdlJoint(j, input), toKdl(j.parent_to_joint_origin_transform),
                           toKdlInertia(*child));
    if (!tree.addSegment(seg, parent.name)) throw InputError(input, "cannot add link '" + child->name + "' to the tree");
    addChildren(*child, tree, input);
  }
}

std::string readFile(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string(), "cannot open the URDF file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

const char* armName(Arm arm) { return arm == Arm::Left ? "left" : "right"; }

KDL::Tree kdlTreeFromUrdf(const urdf::ModelInterface& model, const std::string& input) {
  const urdf::LinkConstSharedPtr root = model.getRoot();
  if (!root) throw InputError(input, "the URDF has no root link");
  KDL::Tree tree(root->name);
  addChildren(*root, tree, input);
  return tree;
}

RobotModel RobotModel::load(const std::filesystem::path& urdf_file) {
  const std::string in = urdf_file.string();
  if (!std::filesystem::is_regular_file(urdf_file)) throw InputError(in, "no such URDF file");
  const std::string xml = readFile(urdf_file);
  urdf::ModelInterfaceSharedPtr parsed = urdf::parseURDF(xml);
  if (!parsed) throw InputError(in, "not a valid URDF (urdfdom could not parse it)");

  auto d = std::make_shared<Data>();
  d->path = urdf_file;
  d->urdf = parsed;
  d->tree = kdlTreeFromUrdf(*parsed, in);
  if (!parsed->getLink(d->base_link)) throw InputError(in, "no link '" + d->base_link + "'");

  // Baxter's usual neutral pose (rad), chain order s0 s1 e0 e1 w0 w1 w2: elbows bent, the
  // grippers at about (0.65, +-0.84, 0.06) m pointing down; about 0.23 of each range from a limit.
  const ArmJoints neutral = (ArmJoints() << 0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0).finished();
  static const std::array<const char*, kArmJoints> kSuffix = {"s0", "s1", "e0", "e1", "w0", "w1", "w2"};

  for (Arm arm : {Arm::Left, Arm::Right}) {
    const int a = armIndex(arm);
    const std::string prefix = std::string(armName(arm)) + "_";
    d->tip_link[a] = prefix + "gripper";
    if (!parsed->getLink(d->tip_link[a])) throw InputError(in, "no link '" + d->tip_link[a] + "'");
    KDL::Chain& chain = d->chain[a];
    if (!d->tree.getChain(d->base_link, d->tip_link[a], chain))
      throw InputError(in, "no chain from '" + d->base_link + "' to '" + d->tip_link[a] + "'");
    if (chain.getNrOfJoints() != kArmJoints)
      throw InputError(in, "chain to '" + d->tip_link[a] + "' has " + std::to_string(chain.getNrOfJoints()) +
                               " joints, expected " + std::to_string(kArmJoints));
    int k = 0;
    for (const KDL::Segment& seg : chain.segments) {
      const KDL::Joint& kj = seg.getJoint();
      if (kj.getType() == KDL::Joint::Fixed) continue;
      const std::string& name = kj.getName();
      if (name != prefix + kSuffix[k])
        throw InputError(in, "joint " + std::to_string(k) + " of the " + armName(arm) + " arm is '" + name +
                                 "', expected '" + prefix + kSuffix[k] + "'");
      const urdf::JointConstSharedPtr uj = parsed->getJoint(name);
      if (!uj || uj->type != urdf::Joint::REVOLUTE || !uj->limits)
        throw InputError(in, "joint '" + name + "' must be revolute with limits");
      if (!(uj->limits->lower < uj->limits->upper))
        throw InputError(in, "joint '" + name + "' has lower >= upper");
      d->joint_names[a][k] = name;
      d->lower[a][k] = uj->limits->lower;
      d->upper[a][k] = uj->limits->upper;
      ++k;
    }
    d->neutral[a] = neutral.cwiseMax(d->lower[a]).cwiseMin(d->upper[a]);
  }
  return RobotModel(std::move(d));
}

RobotModel RobotModel::loadDefault() { return load(modelsDir() / "baxter" / "baxter.urdf"); }

const std::filesystem::path& RobotModel::path() const { return data_->path; }
const std::string& RobotModel::baseLink() const { return data_->base_link; }
const std::string& RobotModel::tipLink(Arm arm) const { return data_->tip_link[armIndex(arm)]; }
const KDL::Chain& RobotModel::chain(Arm arm) const { return data_->chain[armIndex(arm)]; }
const KDL::Tree& RobotModel::tree() const { return data_->tree; }
const std::array<std::string, kArmJoints>& RobotModel::jointNames(Arm arm) const {
  return data_->joint_names[armIndex(arm)];
}
const ArmJoints& RobotModel::lowerLimits(Arm arm) const { return data_->lower[armIndex(arm)]; }
const ArmJoints& RobotModel::upperLimits(Arm arm) const { return data_->upper[armIndex(arm)]; }
const ArmJoints& RobotModel::neutral(Arm arm) const { return data_->neutral[armIndex(arm)]; }
const urdf::ModelInterface& RobotModel::urdf() const { return *data_->urdf; }
std::shared_ptr<const urdf::ModelInterface> RobotModel::urdfShared() const { return data_->urdf; }

bool RobotModel::withinLimits(Arm arm, const ArmJoints& q, double tol) const {
  if (!q.allFinite()) return false;
  const int a = armIndex(arm);
  return ((q.array() >= data_->lower[a].array() - tol) && (q.array() <= data_->upper[a].array() + tol)).all();
}

Isometry3 toIsometry(const urdf::Pose& p) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

}  // namespace unidiff
