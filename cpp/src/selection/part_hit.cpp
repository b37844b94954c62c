#include "unidiff/selection/part_hit.hpp"

#include <cmath>

namespace unidiff {

bool landsOnPart(const Eigen::Vector3f& centre, const Eigen::Matrix3Xf& P, const Eigen::Matrix3Xf& Pt, float scale,
                 const PartHitConfig& cfg) {
  if (Pt.cols() == 0) return false;
  const float to_part = std::sqrt((Pt.colwise() - centre).colwise().squaredNorm().minCoeff()) * scale;
  const float to_object = P.cols() ? std::sqrt((P.colwise() - centre).colwise().squaredNorm().minCoeff()) * scale : to_part;
  return to_part <= cfg.reach && to_part <= to_object + cfg.slack;
}

}  // namespace unidiff
