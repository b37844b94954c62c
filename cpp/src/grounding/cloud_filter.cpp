#include "unidiff/grounding/cloud_filter.hpp"

#include <cmath>

#include <pcl/common/common.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/filters/voxel_grid.h>

namespace unidiff {

namespace {
pcl::PointXYZ mapPoint(const Isometry3& T, const pcl::PointXYZ& p) {
  const Eigen::Vector3d q = T * Eigen::Vector3d(p.x, p.y, p.z);
  return {static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
}
}  // namespace

Cloud selectAndTransform(const Cloud& cloud, const std::vector<int>& indices, const Isometry3& T) {
  Cloud out;
  out.reserve(indices.size());
  for (int i : indices) {
    const auto& p = cloud.points[static_cast<std::size_t>(i)];
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.push_back(mapPoint(T, p));
  }
  return out;
}

Cloud validTransformed(const Cloud& cloud, const Isometry3& T) {
  Cloud out;
  out.reserve(cloud.size());
  for (const auto& p : cloud.points) {
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.push_back(mapPoint(T, p));
  }
  return out;
}

Cloud removeStatisticalOutliers(const Cloud& cloud, int neighbours, double std_ratio) {
  if (static_cast<int>(cloud.size()) <= neighbours) return cloud;
  pcl::StatisticalOutlierRemoval<pcl::PointXYZ> sor;
  sor.setInputCloud(cloud.makeShared());
  sor.setMeanK(neighbours);
  sor.setStddevMulThresh(std_ratio);
  Cloud out;
  sor.filter(out);
  return out;
}

Cloud voxelDownsample(const Cloud& cloud, double leaf) {
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud.makeShared());
  const auto l = static_cast<float>(leaf);
  grid.setLeafSize(l, l, l);
  Cloud out;
  grid.filter(out);
  return out;
}

Cloud voxelDownsampleToCount(const Cloud& cloud, int target) {
  if (static_cast<int>(cloud.size()) <= target) return cloud;
  pcl::PointXYZ lo_pt, hi_pt;
  pcl::getMinMax3D(cloud, lo_pt, hi_pt);
  const double diag = (hi_pt.getVector3fMap() - lo_pt.getVector3fMap()).norm();
  // Count falls as the leaf grows. Keep `hi` a leaf whose result fits.
  double lo = std::max(diag / 1000.0, 1e-4), hi = std::max(diag, 1e-3);
  Cloud best = voxelDownsample(cloud, hi);
  for (int it = 0; it < 14; ++it) {
    const double mid = std::sqrt(lo * hi);
    Cloud c = voxelDownsample(cloud, mid);
    if (static_cast<int>(c.size()) <= target) {
      hi = mid;
      best = std::move(c);
      if (static_cast<int>(best.size()) >= 0.9 * target) break;
    } else {
      lo = mid;
    }
  }
  return best;
}

}  // namespace unidiff
