#include "unidiff/common/transform.hpp"

#include <Eigen/SVD>

#include "unidiff/common/error.hpp"

namespace unidiff {

bool isRigid(const Eigen::Matrix4d& m, double tol) {
  if (!m.allFinite()) return false;
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tol) return false;
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  if ((r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() > tol) return false;
  return std::abs(r.determinant() - 1.0) <= tol;
}

Isometry3 toIsometry(const Eigen::Matrix4d& m, const std::string& input, double tol) {
  if (!isRigid(m, tol)) {
    throw InputError(input, "not a rigid transform (rotation must be orthonormal with det +1, last row 0 0 0 1)");
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  Isometry3 t = Isometry3::Identity();
  t.linear() = svd.matrixU() * svd.matrixV().transpose();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

}  // namespace unidiff
