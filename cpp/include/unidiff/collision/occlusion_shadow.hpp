#pragma once
// What the camera cannot see behind an object's visible surface. One view
// shows only the near side of a part; a gripper whose far pad is planned
// into the unseen side passes the check against the cloud and then presses
// into the real object. The shadow is a prior on that side: points filling
// each camera ray from a visible surface point to `depth` behind it, added
// to the cloud the gripper is checked against. A part at most that thick
// (a handle, a rim) is then occupied where it really is; behind a thicker
// one the check stays optimistic, as before.
#include <vector>

#include <Eigen/Core>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

namespace unidiff {

struct ShadowConfig {
  double depth = 0.015;  ///< m behind each visible point (0 = no shadow): about a handle's thickness
  double step = 0.003;   ///< m between shadow points along a ray, and the voxel the surface is thinned to first
  /// m; the same for dual-arm tasks, whose parts are thicker: slabs 16 to
  /// 25 mm, basin walls and rims, pot handles. At 15 mm a pad planned into
  /// the unseen underside of a keyboard, 20 to 45 mm behind what the camera
  /// saw, passed the scene check: on the first 10 Table 2 scenes per
  /// category, 35 mm took the pairs clear of the mesh from 0.65 to 0.93
  /// (25 mm: 0.80) with GSR 0.42 both (README, "Planning a dual-arm pair").
  double depth_dual = 0.035;

  /// Throws InputError naming the field when a value is negative, not finite,
  /// or the step is 0 while depth is not.
  void validate() const;
};

/// Shadow points of `surface` (base frame, m; non-finite points skipped) seen
/// from `camera_centre`: the surface thinned to one point per `step` voxel,
/// then each such point moved `step`, 2 `step`, ... up to `depth` further
/// along its camera ray. Empty when depth is 0.
pcl::PointCloud<pcl::PointXYZ> occlusionShadow(const std::vector<Eigen::Vector3d>& surface,
                                               const Eigen::Vector3d& camera_centre, const ShadowConfig& cfg);

/// How far the point `x` lies hidden behind `surface` as seen from
/// `camera_centre`: the largest amount by which x is farther from the camera
/// than a surface point whose ray passes within `ray_radius` of x (m, base
/// frame); 0 when no surface point is in front of it.
double hiddenDepth(const std::vector<Eigen::Vector3d>& surface, const Eigen::Vector3d& camera_centre,
                   const Eigen::Vector3d& x, double ray_radius);

}  // namespace unidiff
