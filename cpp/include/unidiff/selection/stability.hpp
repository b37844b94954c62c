#pragma once
// Whether grippers hold what they close on, judged on the observed cloud:
// the pads' first-touch patches on P (findPadContacts, normals estimated from
// the view and oriented to the pad pressing on them) and the settings of
// their force closure (Ferrari-Canny epsilon), which the dual-arm pair stage
// takes over both grippers' contacts together. One gripper alone is almost
// never in force closure on one view's normals (they tilt towards the
// camera at the silhouettes the pads touch), so single-arm selection does
// not use it.
#include <vector>

#include "unidiff/robot/gripper.hpp"
#include "unidiff/selection/force_closure.hpp"
#include "unidiff/selection/pad_contacts.hpp"
#include "unidiff/selection/surface_points.hpp"

namespace unidiff {

struct StabilityConfig {
  double normal_radius = 0.01;       ///< m; neighbourhood of the surface normals of P
  /// m; P's normals are estimated on the observed object points down-sampled
  /// to this voxel, not on P itself: P's voxel grows with the object (about
  /// 8 mm on a laptop), and a 10 mm neighbourhood in such a cloud holds a row
  /// of points or two, whose PCA normal points anywhere across them.
  double normal_voxel = 0.002;
  ForceClosureConfig force_closure;  ///< friction, cone edges and the epsilon threshold
  PadContactConfig contacts{0.003, 4, true};  ///< normals of the observed P are sign-ambiguous at silhouettes
};

/// Both pads' contacts of the open gripper at `T_base_grasp` on `surface`.
std::vector<Contact> padContacts(const GripperModel& gripper, const SurfacePoints& surface, const Isometry3& T_base_grasp,
                                 const StabilityConfig& cfg);

}  // namespace unidiff
