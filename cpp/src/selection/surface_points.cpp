#include "unidiff/selection/surface_points.hpp"

#include <stdexcept>

namespace unidiff {

SurfacePoints::SurfacePoints(std::vector<Eigen::Vector3d> points, std::vector<Eigen::Vector3d> normals,
                             std::vector<int> labels)
    : points_(std::move(points)), normals_(std::move(normals)), labels_(std::move(labels)) {
  if (normals_.size() != points_.size() || labels_.size() != points_.size()) {
    throw std::invalid_argument("SurfacePoints: points, normals and labels differ in size");
  }
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points_.size());
  for (const auto& p : points_) cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  tree_ = std::make_shared<pcl::KdTreeFLANN<pcl::PointXYZ>>();
  if (!cloud->empty()) tree_->setInputCloud(cloud);
}

void SurfacePoints::radiusSearch(const Eigen::Vector3d& centre, double radius, std::vector<int>& out) const {
  out.clear();
  if (points_.empty()) return;
  std::vector<float> d2;
  const pcl::PointXYZ q(static_cast<float>(centre.x()), static_cast<float>(centre.y()), static_cast<float>(centre.z()));
  tree_->radiusSearch(q, radius, out, d2);
}

}  // namespace unidiff
