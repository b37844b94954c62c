#pragma once
// An object's surface as points with outward normals and a part label each:
// samples of a ground-truth mesh (training labels) or an observed cloud with
// estimated normals (runtime). Immutable; radius queries are thread-safe.
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_types.h>

namespace unidiff {

class SurfacePoints {
 public:
  /// `normals` unit and outward; `labels` the part index of each point (-1 unknown). Sizes must match.
  SurfacePoints(std::vector<Eigen::Vector3d> points, std::vector<Eigen::Vector3d> normals, std::vector<int> labels);

  std::size_t size() const { return points_.size(); }
  const Eigen::Vector3d& point(std::size_t i) const { return points_[i]; }
  const Eigen::Vector3d& normal(std::size_t i) const { return normals_[i]; }
  int label(std::size_t i) const { return labels_[i]; }

  /// Indices of the points within `radius` (m) of `centre`, appended to `out` (cleared first).
  void radiusSearch(const Eigen::Vector3d& centre, double radius, std::vector<int>& out) const;

 private:
  std::vector<Eigen::Vector3d> points_, normals_;
  std::vector<int> labels_;
  std::shared_ptr<pcl::KdTreeFLANN<pcl::PointXYZ>> tree_;
};

/// An observed cloud as a surface (runtime force closure): each normal by
/// PCA over the points of `search_surface` (default: `points` themselves)
/// within `radius` m (PCL), oriented towards `viewpoint`, the camera, since
/// every surface one view sees faces it; labels -1. Points with fewer than 3
/// neighbours are dropped. A down-sampled cloud should take its normals from
/// a denser one: at a voxel near the radius the neighbourhood is a row of
/// points or two, whose PCA normal points anywhere across them.
SurfacePoints estimateSurface(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& viewpoint, double radius,
                              const std::vector<Eigen::Vector3d>* search_surface = nullptr);

}  // namespace unidiff
