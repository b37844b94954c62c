#include "unidiff/collision/occlusion_shadow.hpp"

#include <cmath>
#include <cstdint>
#include <unordered_set>

#include "unidiff/common/error.hpp"

namespace unidiff {

void ShadowConfig::validate() const {
  if (!(std::isfinite(depth) && depth >= 0)) throw InputError("ShadowConfig.depth", "must be a finite length >= 0 m");
  if (!(std::isfinite(depth_dual) && depth_dual >= 0))
    throw InputError("ShadowConfig.depth_dual", "must be a finite length >= 0 m");
  if (!(std::isfinite(step) && step >= 0)) throw InputError("ShadowConfig.step", "must be a finite length >= 0 m");
  if ((depth > 0 || depth_dual > 0) && !(step > 0))
    throw InputError("ShadowConfig.step", "must be > 0 m when a shadow depth is");
}

pcl::PointCloud<pcl::PointXYZ> occlusionShadow(const std::vector<Eigen::Vector3d>& surface,
                                               const Eigen::Vector3d& camera_centre, const ShadowConfig& cfg) {
  pcl::PointCloud<pcl::PointXYZ> out;
  if (!(cfg.depth > 0)) return out;
  const int layers = static_cast<int>(std::floor(cfg.depth / cfg.step + 1e-9));
  // One surface point per voxel (the first one met), so a dense view does
  // not multiply into a dense shadow.
  std::unordered_set<std::uint64_t> seen;
  auto key = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector3d v = (p / cfg.step).array().floor();
    auto bits = [](double x) { return static_cast<std::uint64_t>(static_cast<std::int64_t>(x) & 0x1FFFFF); };
    return bits(v.x()) | (bits(v.y()) << 21) | (bits(v.z()) << 42);
  };
  for (const Eigen::Vector3d& p : surface) {
    if (!p.allFinite() || !seen.insert(key(p)).second) continue;
    const Eigen::Vector3d ray = p - camera_centre;
    const double range = ray.norm();
    if (!(range > 0)) continue;
    const Eigen::Vector3d u = ray / range;
    for (int i = 1; i <= layers; ++i) {
      const Eigen::Vector3d s = p + (i * cfg.step) * u;
      out.push_back(pcl::PointXYZ(static_cast<float>(s.x()), static_cast<float>(s.y()), static_cast<float>(s.z())));
    }
  }
  return out;
}

double hiddenDepth(const std::vector<Eigen::Vector3d>& surface, const Eigen::Vector3d& camera_centre,
                   const Eigen::Vector3d& x, double ray_radius) {
  const Eigen::Vector3d ray = x - camera_centre;
  const double range = ray.norm();
  if (!(range > 0)) return 0.0;
  const Eigen::Vector3d u = ray / range;
  double deepest = 0.0;
  for (const Eigen::Vector3d& p : surface) {
    const Eigen::Vector3d v = p - camera_centre;
    const double along = v.dot(u);
    if (along >= range - deepest) continue;  // behind x, or no deeper than what was found
    if ((v - along * u).squaredNorm() <= ray_radius * ray_radius) deepest = range - along;
  }
  return deepest;
}

}  // namespace unidiff
