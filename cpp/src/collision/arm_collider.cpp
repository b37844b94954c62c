#include "unidiff/collision/arm_collider.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <kdl/chain.hpp>
#include <urdf_model/model.h>


namespace unidiff {

namespace {

std::size_t index(Arm arm) { return arm == Arm::Left ? 0 : 1; }

Isometry3 poseOf(const KDL::Frame& f) {
  Isometry3 T = Isometry3::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) T.linear()(r, c) = f.M(r, c);
    T.translation()(r) = f.p(r);
  }
  return T;
}

/// Distance from p to the segment [a, b].
double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

/// The pose of `link` in the base frame when only fixed joints lie between
/// them; nullopt otherwise (the link moves).
std::optional<Isometry3> fixedPose(const urdf::ModelInterface& model, urdf::LinkConstSharedPtr link,
                                   const std::string& base) {
  Isometry3 T = Isometry3::Identity();
  while (link && link->name != base) {
    const urdf::JointConstSharedPtr& j = link->parent_joint;
    if (!j || j->type != urdf::Joint::FIXED) return std::nullopt;
    T = toIsometry(j->parent_to_joint_origin_transform) * T;
    link = model.getLink(j->parent_link_name);
  }
  if (!link) return std::nullopt;
  return T;
}

}  // namespace

ArmCollider::ArmCollider(const RobotModel& robot, const pcl::PointCloud<pcl::PointXYZ>& scene_base,
                         const ArmColliderConfig& cfg, const GripperModel* gripper)
    : robot_(robot), gripper_(gripper), cfg_(cfg), points_(new pcl::PointCloud<pcl::PointXYZ>) {
  for (Arm arm : {Arm::Left, Arm::Right}) {
    const KDL::Chain& chain = robot.chain(arm);
    bool beyond_wrist = false;
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      const std::string& name = chain.getSegment(s).getName();
      if (name.size() >= 5 && name.compare(name.size() - 5, 5, "_hand") == 0) beyond_wrist = true;
      const urdf::LinkConstSharedPtr link = robot.urdf().getLink(name);
      if (!link) continue;
      for (const urdf::CollisionSharedPtr& c : link->collision_array) {
        if (!c || !c->geometry || c->geometry->type != urdf::Geometry::CYLINDER) continue;
        const auto* cyl = static_cast<const urdf::Cylinder*>(c->geometry.get());
        const Isometry3 T = toIsometry(c->origin);  // robot_model.hpp
        const Eigen::Vector3d half = T.linear() * Eigen::Vector3d(0, 0, cyl->length / 2);
        capsules_[index(arm)].push_back(
            {s, {name, T.translation() - half, T.translation() + half, cyl->radius + cfg.margin, beyond_wrist}});
      }
    }
  }
  std::vector<urdf::LinkSharedPtr> links;
  robot.urdf().getLinks(links);
  for (const urdf::LinkSharedPtr& link : links) {
    const std::optional<Isometry3> T_base_link = fixedPose(robot.urdf(), link, robot.baseLink());
    if (!T_base_link) continue;
    for (const urdf::CollisionSharedPtr& c : link->collision_array) {
      if (!c || !c->geometry || c->geometry->type != urdf::Geometry::BOX) continue;
      const auto* box = static_cast<const urdf::Box*>(c->geometry.get());
      const Isometry3 T_base_box = *T_base_link * toIsometry(c->origin);
      body_.push_back({link->name, T_base_box, T_base_box.inverse(), Eigen::Vector3d(box->dim.x, box->dim.y, box->dim.z) / 2});
    }
  }
  // Links that touch the body with the arm at zero are mounted on it.
  for (Arm arm : {Arm::Left, Arm::Right}) {
    std::vector<Capsule>& caps = capsules_[index(arm)];
    const std::vector<LinkCapsule> at_zero = place(arm, ArmJoints::Zero(), nullptr);
    for (std::size_t i = 0; i < caps.size(); ++i) caps[i].local.checks_body = !bodyHit(at_zero[i]);
  }
  for (const pcl::PointXYZ& p : scene_base.points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) points_->push_back(p);
  }
  if (!points_->empty()) {
    tree_ = std::make_shared<pcl::KdTreeFLANN<pcl::PointXYZ>>();
    tree_->setInputCloud(points_);
  }
}

std::vector<LinkCapsule> ArmCollider::capsules(Arm arm, const ArmJoints& q) const { return place(arm, q, nullptr); }

std::vector<LinkCapsule> ArmCollider::place(Arm arm, const ArmJoints& q, Isometry3* T_base_grasp) const {
  const KDL::Chain& chain = robot_.chain(arm);
  // Frame of every segment's tip in the base frame, joints in chain order.
  std::vector<Isometry3> frames(chain.getNrOfSegments());
  KDL::Frame F = KDL::Frame::Identity();
  int j = 0;
  for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
    const KDL::Segment& seg = chain.getSegment(s);
    const bool moves = seg.getJoint().getType() != KDL::Joint::None;
    F = F * seg.pose(moves ? q[j] : 0.0);
    if (moves) ++j;
    frames[s] = poseOf(F);
  }
  std::vector<LinkCapsule> out;
  for (const Capsule& c : capsules_[index(arm)]) {
    LinkCapsule placed = c.local;
    placed.a = frames[c.segment] * c.local.a;
    placed.b = frames[c.segment] * c.local.b;
    out.push_back(placed);
  }
  if (T_base_grasp) *T_base_grasp = frames.back();
  return out;
}

std::optional<std::string> ArmCollider::gripperHit(const Isometry3& T_base_grasp) const {
  std::vector<int> found;
  std::vector<float> d2;
  for (const GripperBox& b : gripper_->boxes()) {
    const Isometry3 T = T_base_grasp * gripper_->T_grasp_box(b, gripper_->widthMax());
    const Eigen::Vector3d half = b.size / 2 + Eigen::Vector3d::Constant(cfg_.margin);
    const Eigen::Vector3d c = T.translation();
    if (tree_->radiusSearch(pcl::PointXYZ(static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())),
                            half.norm(), found, d2) <= cfg_.allowed_points) {
      continue;
    }
    const Isometry3 T_box_base = T.inverse();
    int inside = 0;
    for (int i : found) {
      const pcl::PointXYZ& p = points_->points[static_cast<std::size_t>(i)];
      const Eigen::Vector3d local = T_box_base * Eigen::Vector3d(p.x, p.y, p.z);
      if ((local.cwiseAbs().array() <= half.array()).all() && ++inside > cfg_.allowed_points) return "gripper " + b.name;
    }
  }
  return std::nullopt;
}

std::optional<std::string> ArmCollider::bodyHit(const LinkCapsule& c) const {
  // Points along the axis at most 1 cm apart, each against every box.
  const int steps = std::max(1, static_cast<int>(std::ceil((c.b - c.a).norm() / 0.01)));
  for (const BodyBox& box : body_) {
    const Eigen::Vector3d half = box.half + Eigen::Vector3d::Constant(cfg_.margin);
    for (int i = 0; i <= steps; ++i) {
      const Eigen::Vector3d local = box.T_box_base * (c.a + (c.b - c.a) * (static_cast<double>(i) / steps));
      if ((local.cwiseAbs() - half).cwiseMax(0.0).norm() <= c.radius) return c.link + " against " + box.link;
    }
  }
  return std::nullopt;
}

std::optional<std::string> ArmCollider::hit(Arm arm, const ArmJoints& q, bool up_to_wrist) const {
  if (!cfg_.enabled) return std::nullopt;
  std::vector<int> found;
  std::vector<float> d2;
  Isometry3 T_base_grasp = Isometry3::Identity();
  const std::vector<LinkCapsule> links = place(arm, q, &T_base_grasp);
  for (const LinkCapsule& c : links) {
    if (!c.checks_body) continue;
    if (auto b = bodyHit(c)) return b;
  }
  if (!tree_) return std::nullopt;
  if (gripper_ && !up_to_wrist) {
    if (auto g = gripperHit(T_base_grasp)) return g;
  }
  for (const LinkCapsule& c : links) {
    if (up_to_wrist && c.beyond_wrist) continue;
    const Eigen::Vector3d mid = (c.a + c.b) / 2;
    const pcl::PointXYZ centre(static_cast<float>(mid.x()), static_cast<float>(mid.y()), static_cast<float>(mid.z()));
    const double reach = (c.b - c.a).norm() / 2 + c.radius;
    if (tree_->radiusSearch(centre, reach, found, d2) <= cfg_.allowed_points) continue;
    int inside = 0;
    for (int i : found) {
      const pcl::PointXYZ& p = points_->points[static_cast<std::size_t>(i)];
      if (segmentDistance(Eigen::Vector3d(p.x, p.y, p.z), c.a, c.b) <= c.radius && ++inside > cfg_.allowed_points) {
        return c.link;
      }
    }
  }
  return std::nullopt;
}

}  // namespace unidiff
