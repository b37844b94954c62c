#include "unidiff/collision/gripper_pair.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "unidiff/common/error.hpp"

namespace unidiff {
namespace {

fcl::AABBd grown(const fcl::AABBd& b, double margin) {
  fcl::AABBd g = b;
  g.min_.array() -= margin;
  g.max_.array() += margin;
  return g;
}

}  // namespace

bool grippersCollide(const PlacedGripper& a, const PlacedGripper& b, double clearance) {
  if (!(std::isfinite(clearance) && clearance >= 0)) throw InputError("clearance", "must be a finite length >= 0 m");
  if (!grown(a.aabb(), clearance).overlap(b.aabb())) return false;
  const fcl::CollisionRequestd request;
  const fcl::DistanceRequestd distance_request;
  for (std::size_t i = 0; i < a.numBoxes(); ++i) {
    const fcl::AABBd box_a = grown(a.box(i).getAABB(), clearance);
    if (!box_a.overlap(b.aabb())) continue;
    for (std::size_t j = 0; j < b.numBoxes(); ++j) {
      if (!box_a.overlap(b.box(j).getAABB())) continue;
      fcl::CollisionResultd result;
      if (fcl::collide(&a.box(i), &b.box(j), request, result) > 0) return true;
      if (clearance > 0) {
        fcl::DistanceResultd d;
        fcl::distance(&a.box(i), &b.box(j), distance_request, d);
        if (d.min_distance < clearance) return true;
      }
    }
  }
  return false;
}

bool grippersCollide(const GripperCollisionModel& a, const Isometry3& T_base_grasp_a, double width_a,
                     const GripperCollisionModel& b, const Isometry3& T_base_grasp_b, double width_b,
                     double clearance) {
  PlacedGripper pa(a), pb(b);
  pa.place(T_base_grasp_a, width_a);
  pb.place(T_base_grasp_b, width_b);
  return grippersCollide(pa, pb, clearance);
}

double grippersDistance(const PlacedGripper& a, const PlacedGripper& b) {
  const fcl::CollisionRequestd request;
  const fcl::DistanceRequestd distance_request;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < a.numBoxes(); ++i) {
    for (std::size_t j = 0; j < b.numBoxes(); ++j) {
      // The AABBs' distance is a lower bound on the boxes'.
      if (a.box(i).getAABB().distance(b.box(j).getAABB()) >= best) continue;
      fcl::CollisionResultd result;
      if (fcl::collide(&a.box(i), &b.box(j), request, result) > 0) return 0.0;
      fcl::DistanceResultd d;
      fcl::distance(&a.box(i), &b.box(j), distance_request, d);
      best = std::min(best, std::max(0.0, d.min_distance));
    }
  }
  return best;
}

}  // namespace unidiff
