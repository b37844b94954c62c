#pragma once
// Eigen (double) <-> Bullet (btScalar, float in Debian's build) conversions,
// explicit so that -Wconversion sees every narrowing once, here.
#include <Eigen/Geometry>

#include <LinearMath/btTransform.h>

#include "unidiff/common/transform.hpp"

namespace unidiff {

inline btScalar toBt(double x) { return static_cast<btScalar>(x); }
inline btVector3 toBt(const Eigen::Vector3d& v) { return btVector3(toBt(v.x()), toBt(v.y()), toBt(v.z())); }
inline btQuaternion toBt(const Eigen::Quaterniond& q) { return btQuaternion(toBt(q.x()), toBt(q.y()), toBt(q.z()), toBt(q.w())); }
inline btTransform toBt(const Isometry3& T) {
  return btTransform(toBt(Eigen::Quaterniond(T.rotation()).normalized()), toBt(Eigen::Vector3d(T.translation())));
}

inline Eigen::Vector3d toEigen(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Quaterniond toEigen(const btQuaternion& q) { return Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).normalized(); }
inline Isometry3 toEigen(const btTransform& T) {
  Isometry3 out = Isometry3::Identity();
  out.linear() = toEigen(T.getRotation()).toRotationMatrix();
  out.translation() = toEigen(T.getOrigin());
  return out;
}

}  // namespace unidiff
