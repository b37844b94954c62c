#include "support/box_surface.hpp"

#include <vector>

namespace unidiff::test {

SurfacePoints boxSurface(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double step, int label, double normal_sign) {
  std::vector<Eigen::Vector3d> p, n;
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      for (double u = lo[a]; u <= hi[a] + 1e-9; u += step) {
        for (double v = lo[b]; v <= hi[b] + 1e-9; v += step) {
          Eigen::Vector3d q, nn = Eigen::Vector3d::Zero();
          q[axis] = side ? hi[axis] : lo[axis];
          q[a] = u;
          q[b] = v;
          nn[axis] = normal_sign * (side ? 1.0 : -1.0);
          p.push_back(q);
          n.push_back(nn);
        }
      }
    }
  }
  std::vector<int> labels(p.size(), label);
  return SurfacePoints(std::move(p), std::move(n), std::move(labels));
}

}  // namespace unidiff::test
