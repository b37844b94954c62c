#include "unidiff/selection/surface_points.hpp"

#include <cmath>
#include <stdexcept>

#include <pcl/features/normal_3d.h>

namespace unidiff {

namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr toPcl(const std::vector<Eigen::Vector3d>& points) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const auto& p : points) cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())));
  return cloud;
}

}  // namespace

SurfacePoints::SurfacePoints(std::vector<Eigen::Vector3d> points, std::vector<Eigen::Vector3d> normals,
                             std::vector<int> labels)
    : points_(std::move(points)), normals_(std::move(normals)), labels_(std::move(labels)) {
  if (normals_.size() != points_.size() || labels_.size() != points_.size()) {
    throw std::invalid_argument("SurfacePoints: points, normals and labels differ in size");
  }
  const auto cloud = toPcl(points_);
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

SurfacePoints estimateSurface(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& viewpoint, double radius,
                              const std::vector<Eigen::Vector3d>* search_surface) {
  const auto cloud = toPcl(points);
  pcl::PointCloud<pcl::Normal> normals;
  if (!cloud->empty()) {
    pcl::NormalEstimation<pcl::PointXYZ, pcl::Normal> ne;
    ne.setInputCloud(cloud);
    if (search_surface && !search_surface->empty()) ne.setSearchSurface(toPcl(*search_surface));
    ne.setSearchMethod(std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>());
    ne.setRadiusSearch(radius);
    ne.setViewPoint(static_cast<float>(viewpoint.x()), static_cast<float>(viewpoint.y()), static_cast<float>(viewpoint.z()));
    ne.compute(normals);
  }
  std::vector<Eigen::Vector3d> kept, kept_normals;
  for (std::size_t i = 0; i < normals.size(); ++i) {
    const Eigen::Vector3d n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
    if (!n.allFinite()) continue;
    kept.push_back(points[i]);
    kept_normals.push_back(n.normalized());
  }
  std::vector<int> labels(kept.size(), -1);
  return SurfacePoints(std::move(kept), std::move(kept_normals), std::move(labels));
}

}  // namespace unidiff
