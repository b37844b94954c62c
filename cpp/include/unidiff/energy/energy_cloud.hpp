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

/// Unit surface normals (3 x N) of a cloud: the least-variance axis of the
/// covariance of each point's k nearest points (itself included; all of them
/// when there are fewer), in double precision, as model.py's cloud_normals.
/// The sign is arbitrary (the energy reads n n^T). Fewer than 3 points: zeros.
Eigen::Matrix3Xf cloudNormals(const Eigen::Matrix3Xf& points, int k);

class EnergyCloud {
 public:
  EnergyCloud() = default;
  /// Points already in normalised units, used as given (tests, parity), with
  /// their normals from `normal_neighbours` nearest points when that is > 0
  /// (EnergyModelInfo::normal_neighbours of the model that will read it).
  explicit EnergyCloud(Eigen::Matrix3Xf points, int normal_neighbours = 0);
  /// Points and normals as given (the parity fixture's).
  EnergyCloud(Eigen::Matrix3Xf points, Eigen::Matrix3Xf normals);
  /// P or Pt (metres) -> normalised, voxel centroids (voxels in lexicographic
  /// order as numpy's unique), then an evenly spaced subset of max_points;
  /// normals as the model reads them.
  static EnergyCloud prepare(const Cloud& cloud_m, const Normalisation& n, const EnergyModelInfo& info);

  const Eigen::Matrix3Xf& points() const { return points_; }
  long size() const { return points_.cols(); }
  /// Per point, its surface normal (3 x N); empty when the cloud was made without.
  const Eigen::Matrix3Xf& normals() const { return normals_; }
  bool hasNormals() const { return normals_.cols() == points_.cols() && points_.cols() > 0; }

  /// r0 of the far-field term on this cloud (normalised units); 0 = the
  /// model's. Part guidance reads the part cloud with a tighter one, so that
  /// "near the part" means near enough to grasp it.
  float farRadius() const { return far_radius_; }
  void setFarRadius(float r) { far_radius_ = r; }

 private:
  Eigen::Matrix3Xf points_;
  Eigen::Matrix3Xf normals_;
  float far_radius_ = 0.0f;
};

}  // namespace unidiff
