#pragma once
// Where the two pads of a parallel-jaw gripper touch an object when they
// close from an opening: the +y side meets the surface point of largest y in
// the closing region, the -y side the one of smallest y (grasp frame), the
// fingers' recess behind the pad faces taken into account.
#include <vector>

#include "unidiff/common/transform.hpp"
#include "unidiff/robot/gripper.hpp"
#include "unidiff/selection/force_closure.hpp"
#include "unidiff/selection/surface_points.hpp"

namespace unidiff {

struct PadContactConfig {
  double patch_tolerance = 0.003;  ///< m; points this close to the first-touch plane form the contact patch (pad compliance)
  int max_patch_points = 4;         ///< contacts kept per pad (spread over the patch) for the wrench hull
  /// Normals of an observed cloud are only known up to sign where the view
  /// grazes the surface (the silhouettes, where pads touch): when set, each
  /// normal is taken with the sign that faces the pad pressing on it, so
  /// only the tangent plane of the estimate matters. Off for mesh samples,
  /// whose outward normals are exact.
  bool orient_to_pads = false;
};

struct PadContacts {
  bool touching = false;       ///< surface points lie between the closing pads
  double width = 0;            ///< m; pad gap at contact (largest minus smallest y of those points)
  bool within_pads = false;    ///< both first-touch patches lie on the pads, not on the fingers above them
  std::vector<Contact> plus;   ///< +y pad's contact patch (base frame, inward normals = -outward)
  std::vector<Contact> minus;  ///< -y pad's contact patch
  int part_plus = -1;          ///< majority part label of each patch (-1 none)
  int part_minus = -1;
};

/// Contacts of the gripper at `T_base_grasp`, closing from `open_width`.
PadContacts findPadContacts(const GripperModel& gripper, const SurfacePoints& surface, const Isometry3& T_base_grasp,
                            double open_width, const PadContactConfig& cfg = {});

/// How large a patch the better-placed pad closes on: the area (m^2) of the
/// rectangle in the pad plane (grasp x-z) around its first-touch patch, the
/// `points` (base frame) in the pads' closing region within `tolerance` of the
/// first touch, the larger of the two pads' (0 when nothing lies there).
/// Normals are not needed: on one view a flat wall facing a pad shows as a
/// wide patch at one depth, a sloping or curved side as a rim of a few points.
/// A pad that closes on a line or a point holds the object less well as it
/// rises (SelectionConfig::min_patch_area says what was measured).
double largestPatchArea(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& points,
                        const Isometry3& T_base_grasp, double tolerance);

}  // namespace unidiff
