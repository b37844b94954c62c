#include "unidiff/energy/energy_cloud.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "unidiff/common/error.hpp"

namespace unidiff {

Normalisation Normalisation::fromObject(const Cloud& P, double scale_m) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  long n = 0;
  for (const auto& p : P.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    sum += Eigen::Vector3d(p.x, p.y, p.z);
    ++n;
  }
  if (n == 0) throw InputError("P", "the object cloud has no valid points");
  Normalisation out;
  out.centre = sum / static_cast<double>(n);
  out.scale = scale_m;
  return out;
}

Eigen::Matrix3Xf cloudNormals(const Eigen::Matrix3Xf& points, int k) {
  const long n = points.cols();
  Eigen::Matrix3Xf normals = Eigen::Matrix3Xf::Zero(3, n);
  if (n < 3) return normals;
  const long kk = std::min<long>(std::max(k, 1), n);
  const Eigen::Matrix3Xd pd = points.cast<double>();
  std::vector<double> d2(static_cast<std::size_t>(n));
  std::vector<long> order(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) {
    for (long j = 0; j < n; ++j) d2[static_cast<std::size_t>(j)] = (pd.col(j) - pd.col(i)).squaredNorm();
    std::iota(order.begin(), order.end(), 0L);
    std::nth_element(order.begin(), order.begin() + (kk - 1), order.end(),
                     [&](long a, long b) { return d2[static_cast<std::size_t>(a)] < d2[static_cast<std::size_t>(b)]; });
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (long u = 0; u < kk; ++u) mean += pd.col(order[static_cast<std::size_t>(u)]);
    mean /= static_cast<double>(kk);
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (long u = 0; u < kk; ++u) {
      const Eigen::Vector3d x = pd.col(order[static_cast<std::size_t>(u)]) - mean;
      cov.noalias() += x * x.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);  // eigenvalues ascending
    normals.col(i) = eig.eigenvectors().col(0).cast<float>();
  }
  return normals;
}

EnergyCloud::EnergyCloud(Eigen::Matrix3Xf points, int normal_neighbours) : points_(std::move(points)) {
  if (normal_neighbours > 0) normals_ = cloudNormals(points_, normal_neighbours);
}

EnergyCloud::EnergyCloud(Eigen::Matrix3Xf points, Eigen::Matrix3Xf normals)
    : points_(std::move(points)), normals_(std::move(normals)) {
  if (normals_.cols() != points_.cols()) throw std::invalid_argument("EnergyCloud: one normal per point");
}

EnergyCloud EnergyCloud::prepare(const Cloud& cloud_m, const Normalisation& n, const EnergyModelInfo& info) {
  struct Entry {
    std::array<long long, 3> key;
    Eigen::Vector3d p;
  };
  std::vector<Entry> entries;
  entries.reserve(cloud_m.size());
  for (const auto& q : cloud_m.points) {
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) continue;
    const Eigen::Vector3d u = (Eigen::Vector3d(q.x, q.y, q.z) - n.centre) / n.scale;
    // As numpy: float32 units, floor(u / voxel) in float32.
    const Eigen::Vector3f uf = u.cast<float>();
    Entry e;
    for (int i = 0; i < 3; ++i) e.key[i] = static_cast<long long>(std::floor(uf[i] / info.voxel));
    e.p = uf.cast<double>();
    entries.push_back(e);
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.key < b.key; });
  std::vector<Eigen::Vector3f> centroids;
  for (std::size_t i = 0; i < entries.size();) {
    std::size_t j = i;
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    while (j < entries.size() && entries[j].key == entries[i].key) s += entries[j++].p;
    centroids.push_back((s / static_cast<double>(j - i)).cast<float>());
    i = j;
  }
  const long count = static_cast<long>(centroids.size());
  const long keep = std::min<long>(count, info.max_points);
  Eigen::Matrix3Xf pts(3, keep);
  for (long i = 0; i < keep; ++i) {
    // numpy.linspace(0, count - 1, keep).astype(int64)
    const long src = keep > 1 ? static_cast<long>(static_cast<double>(i) * static_cast<double>(count - 1) /
                                                  static_cast<double>(keep - 1))
                              : 0;
    pts.col(i) = centroids[src];
  }
  return EnergyCloud(std::move(pts), info.normal_neighbours);
}

}  // namespace unidiff
