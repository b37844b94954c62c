#include "unidiff/selection/part_hit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace unidiff {

bool landsOnPart(const Eigen::Vector3f& centre, const Eigen::Matrix3Xf& P, const Eigen::Matrix3Xf& Pt, float scale,
                 const PartHitConfig& cfg) {
  if (Pt.cols() == 0) return false;
  const float to_part = std::sqrt((Pt.colwise() - centre).colwise().squaredNorm().minCoeff()) * scale;
  const float to_object = P.cols() ? std::sqrt((P.colwise() - centre).colwise().squaredNorm().minCoeff()) * scale : to_part;
  return to_part <= cfg.reach && to_part <= to_object + cfg.slack;
}

namespace {
std::vector<Eigen::Vector3d> byPart(const std::vector<Eigen::Vector3d>& P, const std::vector<Eigen::Vector3d>& Pt,
                                    double gap, bool on) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& p : P)
    if ((nearestDistance(Pt, p) <= gap) == on) out.push_back(p);
  return out;
}
}  // namespace

std::vector<Eigen::Vector3d> offPartPoints(const std::vector<Eigen::Vector3d>& P, const std::vector<Eigen::Vector3d>& Pt,
                                           double gap) {
  return byPart(P, Pt, gap, false);
}

std::vector<Eigen::Vector3d> onPartPoints(const std::vector<Eigen::Vector3d>& P, const std::vector<Eigen::Vector3d>& Pt,
                                          double gap) {
  return byPart(P, Pt, gap, true);
}

double nearestDistance(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& x) {
  double best = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : points) best = std::min(best, (p - x).squaredNorm());
  return std::sqrt(best);
}

}  // namespace unidiff
