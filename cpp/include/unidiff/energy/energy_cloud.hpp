#pragma once
// A cloud as the energy reads it: normalised (centred on the object cloud P's
// mean, in units of the model's scale), voxel down-sampled and capped exactly
// as in training. Both clouds of one task share P's normalisation.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "unidiff/energy/energy_weights.hpp"
#include "unidiff/io/scene_cloud.hpp"

namespace unidiff {

/// Metric frame <-> normalised frame: x_n = (x - centre) / scale.
struct Normalisation {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double scale = 1.0;

  /// From the object cloud P (finite points; throws InputError("P") when it has none).
  static Normalisation fromObject(const Cloud& P, double scale_m);

  Eigen::Vector3f toUnits(const Eigen::Vector3d& x) const { return ((x - centre) / scale).cast<float>(); }
  Eigen::Vector3d toMetres(const Eigen::Vector3f& u) const { return u.cast<double>() * scale + centre; }
};

class EnergyCloud {
 public:
  EnergyCloud() = default;
  /// Points already in normalised units, used as given (tests, parity).
  explicit EnergyCloud(Eigen::Matrix3Xf points) : points_(std::move(points)) {}
  /// P or Pt (metres) -> normalised, voxel centroids (voxels in lexicographic
  /// order as numpy's unique), then an evenly spaced subset of max_points.
  static EnergyCloud prepare(const Cloud& cloud_m, const Normalisation& n, const EnergyModelInfo& info);

  const Eigen::Matrix3Xf& points() const { return points_; }
  long size() const { return points_.cols(); }

  /// r0 of the far-field term on this cloud (normalised units); 0 = the
  /// model's. Part guidance reads the part cloud with a tighter one, so that
  /// "near the part" means near enough to grasp it.
  float farRadius() const { return far_radius_; }
  void setFarRadius(float r) { far_radius_ = r; }

 private:
  Eigen::Matrix3Xf points_;
  float far_radius_ = 0.0f;
};

}  // namespace unidiff
