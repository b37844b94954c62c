#pragma once
// Rigid transforms. Names carry frames: T_a_b maps points in frame b to frame a.
#include <Eigen/Geometry>
#include <string>

namespace unidiff {

using Isometry3 = Eigen::Isometry3d;

/// True when `m` is a rigid transform: orthonormal rotation with det +1 (to
/// `tol`), finite entries and last row (0 0 0 1).
bool isRigid(const Eigen::Matrix4d& m, double tol = 1e-5);

/// Converts a 4x4 matrix to an isometry, re-orthonormalising the rotation
/// (SVD) so that round-off in a file does not accumulate. Throws InputError
/// naming `input` when the matrix is not rigid within `tol`.
Isometry3 toIsometry(const Eigen::Matrix4d& m, const std::string& input, double tol = 1e-5);

/// Angle (rad) of the rotation between two orientations.
double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b);

}  // namespace unidiff
