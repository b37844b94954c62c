#pragma once
// Whether a grasp lands on the target part, judged on the clouds: its centre
// is near Pt (within `reach`) and not clearly nearer another part of P.
#include <vector>

#include <Eigen/Core>

namespace unidiff {

struct PartHitConfig {
  float reach = 0.02f;   ///< m: the centre is at most this far from a Pt point
  float slack = 0.003f;  ///< m: and at most this much farther from Pt than from P
};

/// `centre`, `P`, `Pt` in the same frame, `scale` metres per unit of that frame.
bool landsOnPart(const Eigen::Vector3f& centre, const Eigen::Matrix3Xf& P, const Eigen::Matrix3Xf& Pt, float scale,
                 const PartHitConfig& cfg = {});

/// The points of the object cloud `P` farther than `gap` from every point of
/// the part cloud `Pt`: the rest of the object (same frame, metres).
std::vector<Eigen::Vector3d> offPartPoints(const std::vector<Eigen::Vector3d>& P, const std::vector<Eigen::Vector3d>& Pt,
                                           double gap);

/// The points of `P` within `gap` of a point of `Pt`: the part as P sees it
/// (offPartPoints' complement).
std::vector<Eigen::Vector3d> onPartPoints(const std::vector<Eigen::Vector3d>& P, const std::vector<Eigen::Vector3d>& Pt,
                                          double gap);

/// Distance from `x` to the nearest of `points`; infinity when there are none.
double nearestDistance(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& x);

}  // namespace unidiff
