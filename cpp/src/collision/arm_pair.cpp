#include "unidiff/collision/arm_pair.hpp"

#include <algorithm>
#include <cmath>

#include <fcl/narrowphase/distance.h>

namespace unidiff {

namespace {

/// FCL's capsule along a -> b (its local z), with its pose.
struct PlacedCapsule {
  fcl::Capsuled shape;
  fcl::Transform3d pose = fcl::Transform3d::Identity();
};

PlacedCapsule toFcl(const LinkCapsule& c) {
  const Eigen::Vector3d axis = c.b - c.a;
  const double length = axis.norm();
  PlacedCapsule out{fcl::Capsuled(c.radius, length)};
  if (length > 1e-12) out.pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
  out.pose.translation() = 0.5 * (c.a + c.b);
  return out;
}

std::optional<std::string> touching(const std::vector<LinkCapsule>& a, const std::vector<LinkCapsule>& b) {
  const fcl::DistanceRequestd request;
  for (const LinkCapsule& ca : a) {
    const Eigen::Vector3d mid_a = 0.5 * (ca.a + ca.b);
    const double reach_a = 0.5 * (ca.b - ca.a).norm() + ca.radius;
    for (const LinkCapsule& cb : b) {
      // Bounding spheres apart: the capsules are.
      if ((0.5 * (cb.a + cb.b) - mid_a).norm() > reach_a + 0.5 * (cb.b - cb.a).norm() + cb.radius) continue;
      const PlacedCapsule pa = toFcl(ca), pb = toFcl(cb);
      fcl::DistanceResultd result;
      fcl::distance(&pa.shape, pa.pose, &pb.shape, pb.pose, request, result);
      if (result.min_distance <= 0) return ca.link + " against " + cb.link;
    }
  }
  return std::nullopt;
}

}  // namespace

std::optional<std::string> armsMeet(const ArmCollider& links, const ArmMotion& a, const ArmMotion& b,
                                    double sample_step) {
  if (!links.enabled()) return std::nullopt;
  const ArmJoints* pa[] = {&a.start, &a.via, &a.pregrasp, &a.grasp};
  const ArmJoints* pb[] = {&b.start, &b.via, &b.pregrasp, &b.grasp};
  for (int leg = 0; leg < 3; ++leg) {
    const ArmJoints da = *pa[leg + 1] - *pa[leg], db = *pb[leg + 1] - *pb[leg];
    const double span = std::max(da.cwiseAbs().maxCoeff(), db.cwiseAbs().maxCoeff());
    const int n = std::max(1, static_cast<int>(std::ceil(span / std::max(sample_step, 1e-6))));
    for (int i = leg == 0 ? 0 : 1; i <= n; ++i) {
      const double s = static_cast<double>(i) / n;
      if (auto hit = touching(links.capsules(a.arm, *pa[leg] + s * da), links.capsules(b.arm, *pb[leg] + s * db)))
        return hit;
    }
  }
  return std::nullopt;
}

}  // namespace unidiff
