#include "unidiff/dataset/grasp_sampler.hpp"

#include <cmath>
#include <limits>
#include <map>

namespace unidiff {

namespace {

/// The grasp pose whose closing axis (+y) is `y_axis`, approach (+z) `z_axis`,
/// with the grasp centre at `centre`.
Isometry3 graspAt(const GripperModel& g, const Eigen::Vector3d& centre, const Eigen::Vector3d& y_axis,
                  const Eigen::Vector3d& z_axis) {
  Isometry3 T = Isometry3::Identity();
  T.linear().col(1) = y_axis;
  T.linear().col(2) = z_axis;
  T.linear().col(0) = y_axis.cross(z_axis);
  T.translation() = centre - T.linear() * g.graspCentre();
  return T;
}

Eigen::Vector3d gaussian3(std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  return {n(rng), n(rng), n(rng)};
}

}  // namespace

Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Quaterniond q(n(rng), n(rng), n(rng), n(rng));
  q.normalize();
  return q.toRotationMatrix();
}

std::vector<SampledGrasp> sampleAntipodal(const GripperModel& gripper, const SurfacePoints& surface, int n,
                                          const SamplerConfig& cfg, std::mt19937_64& rng) {
  std::vector<SampledGrasp> out;
  if (surface.size() == 0 || n <= 0) return out;
  // Stratified by part: a small part (a mug's handle) gets as many seeds as a large one.
  std::map<int, std::vector<std::size_t>> by_part;
  for (std::size_t i = 0; i < surface.size(); ++i) by_part[surface.label(i)].push_back(i);
  std::vector<const std::vector<std::size_t>*> parts;
  for (const auto& [label, members] : by_part) parts.push_back(&members);
  std::uniform_int_distribution<std::size_t> pick_part(0, parts.size() - 1);
  auto pick = [&](std::mt19937_64& g) {
    const std::vector<std::size_t>& members = *parts[pick_part(g)];
    return members[std::uniform_int_distribution<std::size_t>(0, members.size() - 1)(g)];
  };
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  std::uniform_real_distribution<double> depth(-cfg.depth_jitter_front, cfg.depth_jitter_back);
  const double w_max = gripper.widthMax();
  std::vector<int> near;
  for (int attempt = 0; attempt < 20 * n && static_cast<int>(out.size()) < n; ++attempt) {
    const std::size_t i = pick(rng);
    const Eigen::Vector3d& p = surface.point(i);
    const Eigen::Vector3d& n_out = surface.normal(i);
    // The first surface point facing back along the inward normal.
    surface.radiusSearch(p - n_out * (w_max / 2), w_max / 2 + 0.002, near);
    double best_t = std::numeric_limits<double>::infinity();
    for (int j : near) {
      const auto js = static_cast<std::size_t>(j);
      if (surface.normal(js).dot(n_out) > -0.7) continue;
      const Eigen::Vector3d d = p - surface.point(js);
      const double t = d.dot(n_out);
      if (t < 0.004 || t > w_max) continue;
      if ((d - t * n_out).norm() > 0.002) continue;
      best_t = std::min(best_t, t);
    }
    if (!std::isfinite(best_t)) continue;
    const Eigen::Vector3d centre = p - n_out * (best_t / 2);
    const Eigen::Vector3d u = n_out.unitOrthogonal(), v = n_out.cross(u);
    // Several approaches about the contact axis of each pair (evenly spread from a random start).
    const double a0 = angle(rng);
    for (int k = 0; k < cfg.approaches_per_pair && static_cast<int>(out.size()) < n; ++k) {
      const double a = a0 + 2.0 * M_PI * k / cfg.approaches_per_pair;
      const Eigen::Vector3d z_axis = std::cos(a) * u + std::sin(a) * v;
      // Depth: shift the gripper along its approach so that contacts move along the pads.
      out.push_back({graspAt(gripper, centre + depth(rng) * z_axis, n_out, z_axis), GraspKind::Antipodal});
    }
  }
  return out;
}

std::vector<SampledGrasp> sampleNearSurface(const GripperModel& gripper, const SurfacePoints& surface, int n,
                                            const SamplerConfig& cfg, std::mt19937_64& rng) {
  std::vector<SampledGrasp> out;
  if (surface.size() == 0) return out;
  std::uniform_int_distribution<std::size_t> pick(0, surface.size() - 1);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d centre = surface.point(pick(rng)) + gaussian3(rng, cfg.near_surface_sigma);
    const Eigen::Matrix3d R = randomRotation(rng);
    out.push_back({graspAt(gripper, centre, R.col(1), R.col(2)), GraspKind::NearSurface});
  }
  return out;
}

std::vector<SampledGrasp> perturb(const std::vector<Isometry3>& seeds, int n, const SamplerConfig& cfg,
                                  std::mt19937_64& rng) {
  std::vector<SampledGrasp> out;
  if (seeds.empty()) return out;
  std::uniform_int_distribution<std::size_t> pick(0, seeds.size() - 1);
  for (int k = 0; k < n; ++k) {
    Isometry3 T = seeds[pick(rng)];
    const Eigen::Vector3d w = gaussian3(rng, cfg.perturb_rotation);
    const double angle = w.norm();
    if (angle > 0) T.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix() * T.linear();
    T.translation() += gaussian3(rng, cfg.perturb_translation);
    out.push_back({T, GraspKind::HardNegative});
  }
  return out;
}

}  // namespace unidiff
