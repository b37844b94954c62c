#include "unidiff/grounding/regions.hpp"

#include <algorithm>
#include <cassert>
#include <limits>
#include <random>

#include <Eigen/Eigenvalues>
#include <pcl/kdtree/kdtree_flann.h>

namespace unidiff {

const char* toString(RegionSplit s) {
  switch (s) {
    case RegionSplit::Semantic: return "semantic";
    case RegionSplit::Geometric: return "geometric";
    case RegionSplit::RandomFpsKnn: return "random_fps_knn";
  }
  return "?";
}

namespace {
double meanY(const Cloud& c) {
  double s = 0;
  for (const auto& p : c.points) s += p.y;
  return c.empty() ? 0.0 : s / static_cast<double>(c.size());
}

Regions ordered(Cloud a, Cloud b, RegionSplit split) {
  Regions r;
  r.split = split;
  if (meanY(a) >= meanY(b)) {
    r.left = std::move(a);
    r.right = std::move(b);
  } else {
    r.left = std::move(b);
    r.right = std::move(a);
  }
  return r;
}
}  // namespace

Regions semanticRegions(const Cloud& a, const Cloud& b) { return ordered(a, b, RegionSplit::Semantic); }

Regions geometricSplit(const Cloud& cloud) {
  assert(cloud.size() >= 2);
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : cloud.points) mean += Eigen::Vector2d(p.x, p.y);
  mean /= static_cast<double>(cloud.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : cloud.points) {
    const Eigen::Vector2d d = Eigen::Vector2d(p.x, p.y) - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d axis = eig.eigenvectors().col(1);  // largest eigenvalue
  std::vector<double> proj(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) proj[i] = axis.dot(Eigen::Vector2d(cloud[i].x, cloud[i].y) - mean);
  std::vector<double> sorted = proj;
  const auto mid = sorted.begin() + static_cast<long>(sorted.size() / 2);
  std::nth_element(sorted.begin(), mid, sorted.end());
  const double median = *mid;
  Cloud a, b;
  for (std::size_t i = 0; i < cloud.size(); ++i) (proj[i] < median ? a : b).push_back(cloud[i]);
  return ordered(std::move(a), std::move(b), RegionSplit::Geometric);
}

std::vector<int> farthestPointSample(const Cloud& cloud, int n, int first) {
  const int size = static_cast<int>(cloud.size());
  n = std::min(n, size);
  std::vector<int> out;
  if (n <= 0) return out;
  std::vector<float> d2(cloud.size(), std::numeric_limits<float>::max());
  int current = first;
  for (int k = 0; k < n; ++k) {
    out.push_back(current);
    const Eigen::Vector3f c = cloud[static_cast<std::size_t>(current)].getVector3fMap();
    int next = 0;
    float far = -1;
    for (int i = 0; i < size; ++i) {
      auto& d = d2[static_cast<std::size_t>(i)];
      d = std::min(d, (cloud[static_cast<std::size_t>(i)].getVector3fMap() - c).squaredNorm());
      if (d > far) {
        far = d;
        next = i;
      }
    }
    current = next;
  }
  return out;
}

Regions randomFpsKnnRegions(const Cloud& object, int region_points, std::uint64_t seed, int candidates) {
  assert(object.size() >= 2);
  std::mt19937_64 rng(seed);
  const int size = static_cast<int>(object.size());
  const int first = std::uniform_int_distribution<int>(0, size - 1)(rng);
  const std::vector<int> centres = farthestPointSample(object, std::max(2, candidates), first);
  std::uniform_int_distribution<std::size_t> pick(0, centres.size() - 1);
  const std::size_t i = pick(rng);
  std::size_t j = pick(rng);
  while (j == i) j = pick(rng);

  pcl::KdTreeFLANN<pcl::PointXYZ> tree;
  tree.setInputCloud(object.makeShared());
  const int k = std::clamp(region_points, 1, size);
  auto knn = [&](int centre) {
    std::vector<int> idx;
    std::vector<float> d2;
    tree.nearestKSearch(object[static_cast<std::size_t>(centre)], k, idx, d2);
    Cloud c;
    for (int q : idx) c.push_back(object[static_cast<std::size_t>(q)]);
    return c;
  };
  return ordered(knn(centres[i]), knn(centres[j]), RegionSplit::RandomFpsKnn);
}

}  // namespace unidiff
