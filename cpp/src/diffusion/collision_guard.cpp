#include "unidiff/diffusion/collision_guard.hpp"

#include <cmath>
#include <stdexcept>

namespace unidiff {

CollisionGuard::CollisionGuard(const std::vector<Eigen::Vector3d>& points_m, const GripperModel& gripper,
                               const Normalisation& norm, const CollisionGuardConfig& cfg)
    : weight_(cfg.weight), k_max_(cfg.k_max) {
  if (!(norm.scale > 0) || !(cfg.margin_m >= 0) || !(cfg.weight >= 0) || !std::isfinite(cfg.k_max)) {
    throw std::invalid_argument("CollisionGuard: needs a positive scale, a non-negative margin and weight, a finite k_max");
  }
  const float margin = static_cast<float>(cfg.margin_m / norm.scale);
  Eigen::AlignedBox3f bound;
  for (const GripperBox& b : gripper.boxes()) {
    const Isometry3 T = gripper.T_grasp_box(b, gripper.widthMax());
    Box box{(T.translation() / norm.scale).cast<float>(),
            (b.size / (2 * norm.scale)).cast<float>() + Eigen::Vector3f::Constant(margin)};
    bound.extend(box.centre - box.half);
    bound.extend(box.centre + box.half);
    boxes_.push_back(box);
  }
  sphere_centre_ = bound.center();
  sphere_radius_ = 0.5f * bound.diagonal().norm();
  points_.resize(3, static_cast<Eigen::Index>(points_m.size()));
  for (std::size_t i = 0; i < points_m.size(); ++i) points_.col(static_cast<Eigen::Index>(i)) = norm.toUnits(points_m[i]);
}

template <class Visit>
void CollisionGuard::forEachInside(const GraspPose& H, Visit visit) const {
  const Eigen::Vector3f centre = H.R * sphere_centre_ + H.t;
  const float r2 = sphere_radius_ * sphere_radius_;
  for (Eigen::Index j = 0; j < points_.cols(); ++j) {
    const Eigen::Vector3f p = points_.col(j);
    if ((p - centre).squaredNorm() > r2) continue;
    const Eigen::Vector3f q = H.R.transpose() * (p - H.t);  // grasp frame
    for (const Box& b : boxes_) {
      const Eigen::Vector3f local = q - b.centre;
      const Eigen::Vector3f slack = b.half - local.cwiseAbs();
      if ((slack.array() <= 0.0f).any()) continue;
      int axis = 0;
      const float depth = slack.minCoeff(&axis);
      visit(p, depth, axis, local[axis] >= 0.0f ? 1.0f : -1.0f);
    }
  }
}

float CollisionGuard::evaluate(const GraspPose& H, PoseTangent* grad) const {
  float energy = 0.0f;
  if (grad) grad->setZero();
  forEachInside(H, [&](const Eigen::Vector3f& p, float depth, int axis, float sign) {
    energy += 0.5f * weight_ * depth * depth;
    if (grad) {
      // depth grows as the gripper moves along sign * n (n: the box axis in the
      // world): d depth/dt = sign n; rotating about the grasp origin moves the
      // point, relative to the gripper, by -dw x (p - t): d depth/dw = sign (p - t) x n.
      const Eigen::Vector3f n = sign * H.R.col(axis);
      grad->head<3>() += weight_ * depth * n;
      grad->tail<3>() += weight_ * depth * (p - H.t).cross(n);
    }
  });
  return energy;
}

int CollisionGuard::pointsInside(const GraspPose& H) const {
  int n = 0;
  forEachInside(H, [&](const Eigen::Vector3f&, float, int, float) { ++n; });
  return n;
}

}  // namespace unidiff
