#pragma once
// Whether a grasp lands on the target part, judged on the clouds: its centre
// is near Pt (within `reach`) and not clearly nearer another part of P.
#include <Eigen/Core>

namespace unidiff {

struct PartHitConfig {
  float reach = 0.02f;   ///< m: the centre is at most this far from a Pt point
  float slack = 0.003f;  ///< m: and at most this much farther from Pt than from P
};

/// `centre`, `P`, `Pt` in the same frame, `scale` metres per unit of that frame.
bool landsOnPart(const Eigen::Vector3f& centre, const Eigen::Matrix3Xf& P, const Eigen::Matrix3Xf& Pt, float scale,
                 const PartHitConfig& cfg = {});

}  // namespace unidiff
