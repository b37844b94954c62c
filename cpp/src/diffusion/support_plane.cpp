#include "unidiff/diffusion/support_plane.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace unidiff {

SupportPlaneGuard::SupportPlaneGuard(const Eigen::Vector3d& normal, double offset, const GripperModel& gripper,
                                     const Normalisation& norm, const SupportPlaneConfig& cfg) {
  const double length = normal.norm();
  if (!(length > 0) || !std::isfinite(offset) || !(norm.scale > 0) || !(cfg.margin_m >= 0) || !(cfg.weight >= 0)) {
    throw std::invalid_argument("SupportPlaneGuard: needs a finite plane with a non-zero normal, a positive scale "
                                "and a non-negative margin and weight");
  }
  // n . (c + s u) + d = 0  ->  n . u + (n . c + d) / s = 0
  const Eigen::Vector3d n = normal / length;
  n_ = n.cast<float>();
  d_ = static_cast<float>((n.dot(norm.centre) + offset / length) / norm.scale);
  margin_ = static_cast<float>(cfg.margin_m / norm.scale);
  weight_ = cfg.weight;
  implicit_ = cfg.implicit;
  std::vector<Eigen::Vector3d> corners;
  for (const GripperBox& b : gripper.boxes()) {
    for (const Eigen::Vector3d& c : gripper.boxCorners(b, gripper.widthMax())) corners.push_back(c);
  }
  points_.resize(3, static_cast<Eigen::Index>(corners.size()));
  for (std::size_t j = 0; j < corners.size(); ++j) points_.col(static_cast<Eigen::Index>(j)) = (corners[j] / norm.scale).cast<float>();
}

float SupportPlaneGuard::evaluate(const GraspPose& H, PoseTangent* grad, PoseHessian* gauss_newton) const {
  float energy = 0.0f;
  if (grad) grad->setZero();
  if (gauss_newton) gauss_newton->setZero();
  for (Eigen::Index j = 0; j < points_.cols(); ++j) {
    const Eigen::Vector3f a = H.R * points_.col(j);
    const float r = margin_ - (n_.dot(a + H.t) + d_);
    if (r <= 0.0f) continue;
    energy += 0.5f * weight_ * r * r;
    PoseTangent J;  // dr/dphi: the height grows by n along dt and by a x n along dw (exp(dw) R q moves by dw x a)
    J.head<3>() = -n_;
    J.tail<3>() = -a.cross(n_);
    if (grad) *grad += weight_ * r * J;
    if (gauss_newton && implicit_) *gauss_newton += weight_ * J * J.transpose();
  }
  return energy;
}

float SupportPlaneGuard::clearance(const GraspPose& H) const {
  float lowest = std::numeric_limits<float>::infinity();
  for (Eigen::Index j = 0; j < points_.cols(); ++j) lowest = std::min(lowest, n_.dot(H.R * points_.col(j) + H.t) + d_);
  return lowest;
}

}  // namespace unidiff
