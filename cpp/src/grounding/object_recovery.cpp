#include "unidiff/grounding/object_recovery.hpp"

#include <algorithm>
#include <cmath>

#include <pcl/ModelCoefficients.h>
#include <pcl/common/io.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

namespace unidiff {

std::optional<Plane> fitTablePlane(const Cloud& scene, const GroundingConfig& cfg) {
  if (scene.size() < 3) return std::nullopt;
  pcl::SACSegmentation<pcl::PointXYZ> seg;
  seg.setOptimizeCoefficients(true);
  seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  seg.setAxis(Eigen::Vector3f::UnitZ());
  seg.setEpsAngle(static_cast<float>(cfg.plane_max_tilt_deg * M_PI / 180.0));
  seg.setMethodType(pcl::SAC_RANSAC);
  seg.setDistanceThreshold(cfg.plane_distance);
  seg.setMaxIterations(cfg.plane_iterations);
  seg.setInputCloud(scene.makeShared());
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coeffs;
  seg.segment(inliers, coeffs);
  if (inliers.indices.size() < 3 || coeffs.values.size() != 4) return std::nullopt;
  Plane plane;
  plane.normal = Eigen::Vector3d(coeffs.values[0], coeffs.values[1], coeffs.values[2]);
  plane.offset = coeffs.values[3];
  const double n = plane.normal.norm();
  if (!(n > 0)) return std::nullopt;
  plane.normal /= n;
  plane.offset /= n;
  if (plane.normal.z() < 0) {
    plane.normal = -plane.normal;
    plane.offset = -plane.offset;
  }
  return plane;
}

Cloud pointsAbove(const Cloud& cloud, const Plane& plane, double distance) {
  Cloud out;
  for (const auto& p : cloud.points) {
    if (plane.signedDistance(p.getVector3fMap().cast<double>()) > distance) out.push_back(p);
  }
  return out;
}

Cloud clusterAroundPart(const Cloud& scene_above, const Cloud& part, const GroundingConfig& cfg) {
  Cloud out;
  if (scene_above.empty() || part.empty()) return out;
  const Cloud::Ptr scene = scene_above.makeShared();
  auto tree = std::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(scene);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
  ec.setClusterTolerance(cfg.cluster_tolerance);
  ec.setMinClusterSize(10);
  ec.setMaxClusterSize(static_cast<int>(scene->size()));
  ec.setSearchMethod(tree);
  ec.setInputCloud(scene);
  ec.extract(clusters);
  if (clusters.empty()) return out;

  std::vector<int> cluster_of(scene->size(), -1);
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    for (int i : clusters[c].indices) cluster_of[static_cast<std::size_t>(i)] = static_cast<int>(c);
  }
  // Each part point votes for the cluster of its nearest scene point.
  std::vector<int> votes(clusters.size(), 0);
  std::vector<int> nn(1);
  std::vector<float> d2(1);
  const double max_d2 = 4.0 * cfg.cluster_tolerance * cfg.cluster_tolerance;
  for (const auto& p : part.points) {
    if (tree->nearestKSearch(p, 1, nn, d2) == 1 && d2[0] <= max_d2) {
      const int c = cluster_of[static_cast<std::size_t>(nn[0])];
      if (c >= 0) ++votes[static_cast<std::size_t>(c)];
    }
  }
  const int best = *std::max_element(votes.begin(), votes.end());
  if (best == 0) return out;
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    if (votes[c] * 4 >= best) {
      for (int i : clusters[c].indices) out.push_back(scene->points[static_cast<std::size_t>(i)]);
    }
  }
  return out;
}

}  // namespace unidiff
