#include "unidiff/sim/baxter_multibody.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include <Eigen/Eigenvalues>

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointMotor.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "unidiff/common/error.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/sim/bullet_conversions.hpp"

namespace unidiff {

namespace {

Eigen::Vector3d toEigen(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

bool isMoving(const urdf::Joint& j) {
  return j.type == urdf::Joint::REVOLUTE || j.type == urdf::Joint::CONTINUOUS || j.type == urdf::Joint::PRISMATIC;
}

// Baxter's arm joints are limited to tens of rad/s at most; the motors'
// velocity targets never come near Bullet's default cap of 100.
constexpr double kMaxJointSpeed = 10.0;

/// A link of the robot that does not collide with the links at most
/// kSelfCollisionSkip joints above or below it in the tree. Bullet's own
/// collider skips the parent only; the URDF's cylinders are coarser than the
/// real links and overlap their grandparent within the joint limits (the
/// upper elbow and the upper shoulder at a raised shoulder), which would
/// stop an arm where the real one moves freely.
class RobotLinkCollider : public btMultiBodyLinkCollider {
 public:
  RobotLinkCollider(btMultiBody* body, int link) : btMultiBodyLinkCollider(body, link) {}

  bool checkCollideWithOverride(const btCollisionObject* co) const override {
    const btMultiBodyLinkCollider* other = btMultiBodyLinkCollider::upcast(co);
    if (other && other->m_multiBody == m_multiBody &&
        (withinSkip(m_link, other->m_link) || withinSkip(other->m_link, m_link))) {
      return false;
    }
    return btMultiBodyLinkCollider::checkCollideWithOverride(co);
  }

 private:
  static constexpr int kSelfCollisionSkip = 2;
  /// `ancestor` is at most kSelfCollisionSkip joints above `link` (-1: the base).
  bool withinSkip(int link, int ancestor) const {
    for (int up = 0; up < kSelfCollisionSkip && link >= 0; ++up) {
      link = m_multiBody->getLink(link).m_parent;
      if (link == ancestor) return true;
    }
    return false;
  }
};

}  // namespace

/// URDF links joined by fixed joints: one multibody link (or the base).
struct BaxterMultiBody::LinkGroup {
  std::string head;                        ///< the URDF link whose parent joint moves (or the root)
  const urdf::Joint* joint = nullptr;      ///< that joint; null for the base
  int parent = -1;                         ///< index into groups_ of the parent group
  std::vector<std::pair<urdf::LinkConstSharedPtr, Isometry3>> members;  ///< with T_head_member
  double mass = 0;
  Eigen::Vector3d inertia = Eigen::Vector3d::Zero();  ///< principal moments (kg m^2)
  Isometry3 T_head_com = Isometry3::Identity();       ///< centre of mass, principal axes: Bullet's link frame
};

BaxterMultiBody::BaxterMultiBody(SimWorld& world, const RobotModel& robot, const GripperModel& gripper)
    : world_(world), gripper_(gripper) {
  const urdf::ModelInterface& model = robot.urdf();
  const std::string input = robot.path().string();
  const SimConfig& cfg = world.config();

  // ---- group the links: depth first, so that every parent precedes its children
  std::function<void(const urdf::LinkConstSharedPtr&, const urdf::Joint*, int)> addGroup;
  addGroup = [&](const urdf::LinkConstSharedPtr& head, const urdf::Joint* joint, int parent) {
    const int index = static_cast<int>(groups_.size());
    groups_.push_back(std::make_unique<LinkGroup>());
    groups_.back()->head = head->name;
    groups_.back()->joint = joint;
    groups_.back()->parent = parent;
    std::vector<std::pair<urdf::LinkConstSharedPtr, const urdf::Joint*>> children;
    std::function<void(const urdf::LinkConstSharedPtr&, const Isometry3&)> collect;
    collect = [&](const urdf::LinkConstSharedPtr& link, const Isometry3& T_head_link) {
      groups_[static_cast<std::size_t>(index)]->members.emplace_back(link, T_head_link);
      urdf_links_[link->name] = {index, T_head_link};
      for (const auto& j : link->child_joints) {
        const urdf::LinkConstSharedPtr child = model.getLink(j->child_link_name);
        if (isMoving(*j)) {
          children.emplace_back(child, j.get());
        } else if (j->type == urdf::Joint::FIXED) {
          collect(child, T_head_link * toIsometry(j->parent_to_joint_origin_transform));
        } else {
          throw InputError(input, "joint " + j->name + ": only fixed, revolute and prismatic joints are simulated");
        }
      }
    };
    collect(head, Isometry3::Identity());
    for (const auto& [child, j] : children) addGroup(child, j, index);
  };
  addGroup(model.getRoot(), nullptr, -1);

  // ---- mass properties of each group: sum of its members' inertials about the common centre of mass
  for (auto& g : groups_) {
    double mass = 0;
    Eigen::Vector3d moment = Eigen::Vector3d::Zero();
    for (const auto& [link, T_head_link] : g->members) {
      if (!link->inertial) continue;
      mass += link->inertial->mass;
      moment += link->inertial->mass * (T_head_link * toIsometry(link->inertial->origin)).translation();
    }
    if (mass <= 0) {
      if (g->joint) throw InputError(input, "link " + g->head + " moves but has no mass");
      continue;  // a massless fixed base: nothing to sum
    }
    const Eigen::Vector3d com = moment / mass;
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (const auto& [link, T_head_link] : g->members) {
      if (!link->inertial) continue;
      const urdf::Inertial& in = *link->inertial;
      Eigen::Matrix3d I_local;
      I_local << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      const Isometry3 T_head_inertial = T_head_link * toIsometry(in.origin);
      const Eigen::Matrix3d R = T_head_inertial.linear();
      const Eigen::Vector3d d = T_head_inertial.translation() - com;
      I += R * I_local * R.transpose() + in.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
    // Bullet wants a diagonal inertia: its link frame is the principal frame.
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(I);
    Eigen::Matrix3d axes = eig.eigenvectors();
    if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
    g->mass = mass;
    g->inertia = eig.eigenvalues().cwiseMax(1e-9);
    g->T_head_com.linear() = axes;
    g->T_head_com.translation() = com;
  }

  // ---- the multibody
  const int n_links = static_cast<int>(groups_.size()) - 1;
  const LinkGroup& base = *groups_[0];
  body_ = std::make_unique<btMultiBody>(n_links, toBt(base.mass), toBt(base.inertia), true, false);
  body_->setBaseWorldTransform(toBt(base.T_head_com));
  body_->setHasSelfCollision(true);
  body_->setMaxCoordinateVelocity(toBt(kMaxJointSpeed));
  for (int i = 0; i < n_links; ++i) {
    const LinkGroup& g = *groups_[static_cast<std::size_t>(i + 1)];
    const LinkGroup& p = *groups_[static_cast<std::size_t>(g.parent)];
    // At q = 0 the child's head frame is the joint frame (URDF convention).
    const Isometry3 T_pcom_joint = p.T_head_com.inverse() * urdf_links_.at(g.joint->parent_link_name).second *
                                   toIsometry(g.joint->parent_to_joint_origin_transform);
    const Isometry3 T_com_joint = g.T_head_com.inverse();
    const Eigen::Quaterniond rot_parent_to_this((T_com_joint.linear() * T_pcom_joint.linear().transpose()));
    const Eigen::Vector3d axis = T_com_joint.linear() * toEigen(g.joint->axis).normalized();
    const Eigen::Vector3d pivot_to_com = -T_com_joint.translation();
    if (g.joint->type == urdf::Joint::PRISMATIC) {
      body_->setupPrismatic(i, toBt(g.mass), toBt(g.inertia), g.parent - 1, toBt(rot_parent_to_this), toBt(axis),
                            toBt(Eigen::Vector3d(T_pcom_joint.translation())), toBt(pivot_to_com), true);
    } else {
      body_->setupRevolute(i, toBt(g.mass), toBt(g.inertia), g.parent - 1, toBt(rot_parent_to_this), toBt(axis),
                           toBt(Eigen::Vector3d(T_pcom_joint.translation())), toBt(pivot_to_com), true);
    }
  }
  body_->finalizeMultiDof();
  world.dynamics().addMultiBody(body_.get());

  // ---- collision shapes: one compound per group, in its centre-of-mass frame
  for (std::size_t gi = 0; gi < groups_.size(); ++gi) {
    const LinkGroup& g = *groups_[gi];
    auto compound = std::make_unique<btCompoundShape>();
    for (const auto& [link, T_head_link] : g.members) {
      for (const auto& c : link->collision_array) {
        std::unique_ptr<btCollisionShape> shape;
        switch (c->geometry->type) {
          case urdf::Geometry::BOX: {
            const auto& d = static_cast<const urdf::Box&>(*c->geometry).dim;
            shape = std::make_unique<btBoxShape>(toBt(Eigen::Vector3d(d.x / 2, d.y / 2, d.z / 2)));
            break;
          }
          case urdf::Geometry::CYLINDER: {
            const auto& cyl = static_cast<const urdf::Cylinder&>(*c->geometry);
            shape = std::make_unique<btCylinderShapeZ>(toBt(Eigen::Vector3d(cyl.radius, cyl.radius, cyl.length / 2)));
            break;
          }
          case urdf::Geometry::SPHERE:
            shape = std::make_unique<btSphereShape>(toBt(static_cast<const urdf::Sphere&>(*c->geometry).radius));
            break;
          default:
            throw InputError(input, "link " + link->name + ": mesh collision geometry is not simulated");
        }
        compound->addChildShape(toBt(g.T_head_com.inverse() * T_head_link * toIsometry(c->origin)), shape.get());
        shapes_.push_back(std::move(shape));
      }
    }
    const int link = static_cast<int>(gi) - 1;
    auto collider = std::make_unique<RobotLinkCollider>(body_.get(), link);
    collider->setCollisionShape(compound.get());
    // Bullet multiplies the two bodies' frictions: the robot's 1 leaves each
    // object's own coefficient (gripper.json's pad friction) for the pair.
    collider->setFriction(1);
    if (link < 0) {
      collider->setWorldTransform(toBt(g.T_head_com));
      body_->setBaseCollider(collider.get());
    } else {
      body_->getLink(link).m_collider = collider.get();
    }
    world.dynamics().addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter, btBroadphaseProxy::AllFilter);
    shapes_.push_back(std::move(compound));
    colliders_.push_back(std::move(collider));
  }

  // ---- limits and motors of the moving joints
  motors_.resize(static_cast<std::size_t>(n_links));
  for (int i = 0; i < n_links; ++i) {
    const urdf::Joint& j = *groups_[static_cast<std::size_t>(i + 1)]->joint;
    if (j.limits && j.type != urdf::Joint::CONTINUOUS) {
      limits_.push_back(std::make_unique<btMultiBodyJointLimitConstraint>(body_.get(), i, toBt(j.limits->lower),
                                                                          toBt(j.limits->upper)));
      world.dynamics().addMultiBodyConstraint(limits_.back().get());
    }
  }
  for (const Arm arm : {Arm::Left, Arm::Right}) {
    ArmIndices& a = arms_[static_cast<std::size_t>(arm)];
    auto linkOfJoint = [&](const std::string& joint_name) {
      for (int i = 0; i < n_links; ++i) {
        if (groups_[static_cast<std::size_t>(i + 1)]->joint->name == joint_name) return i;
      }
      throw InputError(input, "joint " + joint_name + " is missing");
    };
    for (int k = 0; k < kArmJoints; ++k) a.joints[static_cast<std::size_t>(k)] = linkOfJoint(robot.jointNames(arm)[static_cast<std::size_t>(k)]);
    // Which finger is on +y of the grasp frame, and which way its joint opens it.
    const Isometry3 T_group_grasp = urdf_links_.at(robot.tipLink(arm)).second;
    for (const char* finger : {"_gripper_l_finger_joint", "_gripper_r_finger_joint"}) {
      const int link = linkOfJoint(std::string(armName(arm)) + finger);
      const urdf::Joint& j = *groups_[static_cast<std::size_t>(link + 1)]->joint;
      const Isometry3 T_grasp_joint =
          T_group_grasp.inverse() * urdf_links_.at(j.parent_link_name).second * toIsometry(j.parent_to_joint_origin_transform);
      const double axis_y = (T_grasp_joint.linear() * toEigen(j.axis).normalized()).y();
      if (T_grasp_joint.translation().y() > 0) {
        a.finger_pos_y = link;
        a.finger_sign_pos_y = axis_y > 0 ? 1 : -1;
      } else {
        a.finger_neg_y = link;
        a.finger_sign_neg_y = axis_y < 0 ? 1 : -1;
      }
    }
    if (a.finger_pos_y < 0 || a.finger_neg_y < 0) throw InputError(input, std::string(armName(arm)) + " gripper: fingers not on both sides");
    for (int k = 0; k < kArmJoints; ++k) {
      const int link = a.joints[static_cast<std::size_t>(k)];
      const urdf::Joint& j = *groups_[static_cast<std::size_t>(link + 1)]->joint;
      motors_[static_cast<std::size_t>(link)] =
          std::make_unique<btMultiBodyJointMotor>(body_.get(), link, 0, toBt(j.limits->effort * cfg.time_step));
    }
    for (const int link : {a.finger_pos_y, a.finger_neg_y}) {
      motors_[static_cast<std::size_t>(link)] = std::make_unique<btMultiBodyJointMotor>(
          body_.get(), link, 0, toBt(gripper.fingerEffort() * cfg.time_step));
    }
  }
  for (const auto& m : motors_) {
    if (m) world.dynamics().addMultiBodyConstraint(m.get());
  }
  for (const Arm arm : {Arm::Left, Arm::Right}) {
    resetArm(arm, robot.neutral(arm));
    resetGripper(arm, gripper.widthMax());
  }
}

BaxterMultiBody::~BaxterMultiBody() {
  for (const auto& m : motors_) {
    if (m) world_.dynamics().removeMultiBodyConstraint(m.get());
  }
  for (const auto& l : limits_) world_.dynamics().removeMultiBodyConstraint(l.get());
  for (const auto& c : colliders_) world_.dynamics().removeCollisionObject(c.get());
  world_.dynamics().removeMultiBody(body_.get());
}

void BaxterMultiBody::setJoint(int link, double q) {
  body_->setJointPos(link, toBt(q));
  body_->setJointVel(link, 0);
}

void BaxterMultiBody::setMotor(int link, double q, double qd, double gain) {
  btMultiBodyJointMotor& m = *motors_[static_cast<std::size_t>(link)];
  m.setPositionTarget(toBt(q), toBt(gain));
  m.setVelocityTarget(toBt(qd), toBt(world_.config().arm_velocity_gain));
}

void BaxterMultiBody::resetArm(Arm arm, const ArmJoints& q) {
  for (int k = 0; k < kArmJoints; ++k) setJoint(arms_[static_cast<std::size_t>(arm)].joints[static_cast<std::size_t>(k)], q[k]);
  setArmTarget(arm, q, ArmJoints::Zero());
  updateLinkTransforms();
}

void BaxterMultiBody::setArmTarget(Arm arm, const ArmJoints& q, const ArmJoints& qd) {
  for (int k = 0; k < kArmJoints; ++k) {
    setMotor(arms_[static_cast<std::size_t>(arm)].joints[static_cast<std::size_t>(k)], q[k], qd[k],
             world_.config().arm_position_gain);
  }
}

ArmJoints BaxterMultiBody::armJoints(Arm arm) const {
  ArmJoints q;
  for (int k = 0; k < kArmJoints; ++k) q[k] = body_->getJointPos(arms_[static_cast<std::size_t>(arm)].joints[static_cast<std::size_t>(k)]);
  return q;
}

void BaxterMultiBody::resetGripper(Arm arm, double width) {
  const ArmIndices& a = arms_[static_cast<std::size_t>(arm)];
  const double opening = (std::clamp(width, gripper_.widthMin(), gripper_.widthMax()) - gripper_.widthMin()) / 2;
  setJoint(a.finger_pos_y, a.finger_sign_pos_y * opening);
  setJoint(a.finger_neg_y, a.finger_sign_neg_y * opening);
  setGripperTarget(arm, width, 0);
  updateLinkTransforms();
}

void BaxterMultiBody::setGripperTarget(Arm arm, double width, double width_rate) {
  const ArmIndices& a = arms_[static_cast<std::size_t>(arm)];
  const double opening = (std::clamp(width, gripper_.widthMin(), gripper_.widthMax()) - gripper_.widthMin()) / 2;
  const double gain = world_.config().finger_position_gain;
  setMotor(a.finger_pos_y, a.finger_sign_pos_y * opening, a.finger_sign_pos_y * width_rate / 2, gain);
  setMotor(a.finger_neg_y, a.finger_sign_neg_y * opening, a.finger_sign_neg_y * width_rate / 2, gain);
}

double BaxterMultiBody::gripperWidth(Arm arm) const {
  return gripper_.widthMin() + fingerOpening(arm, 1) + fingerOpening(arm, -1);
}

double BaxterMultiBody::fingerOpening(Arm arm, int side) const {
  const ArmIndices& a = arms_[static_cast<std::size_t>(arm)];
  return side > 0 ? a.finger_sign_pos_y * body_->getJointPos(a.finger_pos_y)
                  : a.finger_sign_neg_y * body_->getJointPos(a.finger_neg_y);
}

void BaxterMultiBody::updateLinkTransforms() const {
  btAlignedObjectArray<btQuaternion> world_to_local;
  btAlignedObjectArray<btVector3> local_origin;
  body_->forwardKinematics(world_to_local, local_origin);
  body_->updateCollisionObjectWorldTransforms(world_to_local, local_origin);
}

void BaxterMultiBody::applyGravityCompensation() {
  if (!world_.config().gravity_compensation) return;
  updateLinkTransforms();
  // Each joint carries the weight of its subtree: total mass M and first
  // moment S = sum m c, summed leaves first (parents precede children).
  const int n = body_->getNumLinks();
  std::vector<double> M(static_cast<std::size_t>(n));
  std::vector<Eigen::Vector3d> S(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    M[static_cast<std::size_t>(i)] = body_->getLinkMass(i);
    S[static_cast<std::size_t>(i)] = M[static_cast<std::size_t>(i)] * toEigen(body_->getLink(i).m_cachedWorldTransform.getOrigin());
  }
  for (int i = n - 1; i >= 0; --i) {
    const int p = body_->getParent(i);
    if (p >= 0) {
      M[static_cast<std::size_t>(p)] += M[static_cast<std::size_t>(i)];
      S[static_cast<std::size_t>(p)] += S[static_cast<std::size_t>(i)];
    }
  }
  const Eigen::Vector3d g(0, 0, -world_.config().gravity);
  for (int i = 0; i < n; ++i) {
    const btMultibodyLink& link = body_->getLink(i);
    const btTransform& T = link.m_cachedWorldTransform;
    const double m = M[static_cast<std::size_t>(i)];
    double tau = 0;
    if (link.m_jointType == btMultibodyLink::ePrismatic) {
      tau = -toEigen(T.getBasis() * link.getAxisBottom(0)).dot(m * g);
    } else {
      const Eigen::Vector3d axis = toEigen(T.getBasis() * link.getAxisTop(0));
      const Eigen::Vector3d pivot = toEigen(T.getOrigin() - T.getBasis() * link.m_dVector);
      tau = -axis.dot((S[static_cast<std::size_t>(i)] - m * pivot).cross(g));
    }
    body_->addJointTorque(i, toBt(tau));
  }
}

Isometry3 BaxterMultiBody::linkPose(const std::string& urdf_link) const {
  const auto it = urdf_links_.find(urdf_link);
  if (it == urdf_links_.end()) throw std::invalid_argument("BaxterMultiBody: no link " + urdf_link);
  const auto [group, T_head_link] = it->second;
  const btTransform T_world_com =
      group == 0 ? body_->getBaseWorldTransform() : colliders_[static_cast<std::size_t>(group)]->getWorldTransform();
  return toEigen(T_world_com) * groups_[static_cast<std::size_t>(group)]->T_head_com.inverse() * T_head_link;
}

const btCollisionObject* BaxterMultiBody::finger(Arm arm, int side) const {
  const ArmIndices& a = arms_[static_cast<std::size_t>(arm)];
  return colliders_[static_cast<std::size_t>((side > 0 ? a.finger_pos_y : a.finger_neg_y) + 1)].get();
}

std::string BaxterMultiBody::linkName(const btCollisionObject* collider) const {
  for (std::size_t i = 0; i < colliders_.size(); ++i) {
    if (colliders_[i].get() == collider) return groups_[i]->head;
  }
  return "";
}

std::vector<const btCollisionObject*> BaxterMultiBody::colliders() const {
  std::vector<const btCollisionObject*> out;
  for (const auto& c : colliders_) out.push_back(c.get());
  return out;
}

}  // namespace unidiff
