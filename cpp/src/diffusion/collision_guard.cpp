#include "unidiff/diffusion/collision_guard.hpp"

#include <algorithm>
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
  for (const GripperBox& b : gripper.boxes()) {
    const Isometry3 T = gripper.T_grasp_box(b, gripper.widthMax());
    boxes_.push_back(Box{(T.translation() / norm.scale).cast<float>(),
                         (b.size / (2 * norm.scale)).cast<float>() + Eigen::Vector3f::Constant(margin)});
  }
  if (points_m.empty()) return;
  Eigen::AlignedBox3f bound;
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(points_m.size());
  for (const auto& p : points_m) bound.extend(pts.emplace_back(norm.toUnits(p)));
  // 1.5 cm cells, coarser if the points spread so far that the grid would pass 2^21 cells
  cell_ = static_cast<float>(0.015 / norm.scale);
  while ((bound.sizes() / cell_).array().floor().prod() > float(1 << 21)) cell_ *= 2;
  grid_min_ = bound.min();
  dims_ = ((bound.sizes() / cell_).array().floor().cast<int>() + 1).matrix();
  const auto cellOf = [&](const Eigen::Vector3f& p) {
    const Eigen::Vector3i c = ((p - grid_min_) / cell_).array().floor().cast<int>().min(dims_.array() - 1).max(0);
    return (c.x() * dims_.y() + c.y()) * dims_.z() + c.z();
  };
  cell_start_.assign(static_cast<std::size_t>(dims_.prod()) + 1, 0);
  for (const auto& p : pts) ++cell_start_[static_cast<std::size_t>(cellOf(p)) + 1];
  for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
  std::vector<int> next(cell_start_.begin(), cell_start_.end() - 1);
  points_.resize(3, static_cast<Eigen::Index>(pts.size()));
  given_order_.resize(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const int column = next[static_cast<std::size_t>(cellOf(pts[i]))]++;
    points_.col(column) = pts[i];
    given_order_[static_cast<std::size_t>(column)] = static_cast<int>(i);
  }
}

template <class Visit>
void CollisionGuard::forEachInside(const GraspPose& H, Visit visit) const {
  if (points_.cols() == 0) return;
  const Eigen::Matrix3f absR = H.R.cwiseAbs();
  for (const Box& b : boxes_) {
    // the cells under the box's bounding box in the world
    const Eigen::Vector3f centre = H.R * b.centre + H.t, reach = absR * b.half;
    const Eigen::Vector3i lo = ((centre - reach - grid_min_) / cell_).array().floor().cast<int>().max(0);
    const Eigen::Vector3i hi = ((centre + reach - grid_min_) / cell_).array().floor().cast<int>().min(dims_.array() - 1);
    if ((lo.array() > hi.array()).any()) continue;
    for (int x = lo.x(); x <= hi.x(); ++x) {
      for (int y = lo.y(); y <= hi.y(); ++y) {
        const int row = (x * dims_.y() + y) * dims_.z();  // cells lo.z()..hi.z() of a row are contiguous
        for (int j = cell_start_[static_cast<std::size_t>(row + lo.z())],
                 end = cell_start_[static_cast<std::size_t>(row + hi.z() + 1)];
             j < end; ++j) {
          const Eigen::Vector3f q = H.R.transpose() * (points_.col(j) - H.t);  // grasp frame
          const Eigen::Vector3f local = q - b.centre;                           // box frame
          const Eigen::Vector3f slack = b.half - local.cwiseAbs();
          if ((slack.array() <= 0.0f).any()) continue;
          int axis = 0;
          const float depth = slack.minCoeff(&axis);
          visit(j, static_cast<int>(&b - boxes_.data()), depth, axis, local[axis] >= 0.0f ? 1.0f : -1.0f);
        }
      }
    }
  }
}

float CollisionGuard::evaluate(const GraspPose& H, PoseTangent* grad, PoseHessian* gauss_newton) const {
  if (gauss_newton) gauss_newton->setZero();
  // The hits are summed in the order of the points as given, box by box, so
  // that the sums (and the sampler's paths) do not depend on the grid.
  struct Hit {
    int point, box, column, axis;
    float depth, sign;
  };
  thread_local std::vector<Hit> hits;
  hits.clear();
  forEachInside(H, [&](int column, int box, float depth, int axis, float sign) {
    hits.push_back({given_order_[static_cast<std::size_t>(column)], box, column, axis, depth, sign});
  });
  std::sort(hits.begin(), hits.end(),
            [](const Hit& a, const Hit& b) { return a.point != b.point ? a.point < b.point : a.box < b.box; });
  float energy = 0.0f;
  if (grad) grad->setZero();
  for (const Hit& h : hits) {
    energy += 0.5f * weight_ * h.depth * h.depth;
    if (grad) {
      // depth grows as the gripper moves along sign * n (n: the box axis in the
      // world): d depth/dt = sign n; rotating about the grasp origin moves the
      // point, relative to the gripper, by -dw x (p - t): d depth/dw = sign (p - t) x n.
      const Eigen::Vector3f n = h.sign * H.R.col(h.axis);
      grad->head<3>() += weight_ * h.depth * n;
      grad->tail<3>() += weight_ * h.depth * (points_.col(h.column) - H.t).cross(n);
    }
  }
  return energy;
}

int CollisionGuard::pointsInside(const GraspPose& H) const {
  int n = 0;
  forEachInside(H, [&](int, int, float, int, float) { ++n; });
  return n;
}

}  // namespace unidiff
