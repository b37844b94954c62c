#include "unidiff/collision/arm_pair.hpp"

#include <algorithm>
#include <cmath>

#include <fcl/narrowphase/distance.h>

namespace unidiff {

namespace {

/// FCL's capsule along a -> b (its local z), with its pose and bounding sphere.
struct PlacedCapsule {
  const LinkCapsule* link = nullptr;
  fcl::Capsuled shape;
  fcl::Transform3d pose = fcl::Transform3d::Identity();
  double reach = 0;  ///< radius of the bounding sphere about pose.translation()
};

std::vector<PlacedCapsule> toFcl(const std::vector<LinkCapsule>& links) {
  std::vector<PlacedCapsule> out;
  out.reserve(links.size());
  for (const LinkCapsule& c : links) {
    const Eigen::Vector3d axis = c.b - c.a;
    const double length = axis.norm();
    PlacedCapsule p{&c, fcl::Capsuled(c.radius, length), fcl::Transform3d::Identity(), 0.5 * length + c.radius};
    if (length > 1e-12) p.pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
    p.pose.translation() = 0.5 * (c.a + c.b);
    out.push_back(p);
  }
  return out;
}

std::optional<std::string> touching(const std::vector<LinkCapsule>& a, const std::vector<LinkCapsule>& b) {
  const fcl::DistanceRequestd request;
  const std::vector<PlacedCapsule> pa = toFcl(a), pb = toFcl(b);
  for (const PlacedCapsule& ca : pa) {
    for (const PlacedCapsule& cb : pb) {
      // Bounding spheres apart: the capsules are.
      if ((cb.pose.translation() - ca.pose.translation()).norm() > ca.reach + cb.reach) continue;
      fcl::DistanceResultd result;
      fcl::distance(&ca.shape, ca.pose, &cb.shape, cb.pose, request, result);
      if (result.min_distance <= 0) return ca.link->link + " against " + cb.link->link;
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
