#pragma once
// The label of one grasp on a known object: the same collision, contact and
// force-closure code the runtime uses, so a label and a runtime check never
// disagree.
#include <functional>
#include <string>
#include <vector>

#include "unidiff/common/transform.hpp"
#include "unidiff/robot/gripper.hpp"
#include "unidiff/selection/force_closure.hpp"
#include "unidiff/selection/pad_contacts.hpp"

namespace unidiff {

struct LabelConfig {
  ForceClosureConfig force_closure;
  PadContactConfig contacts;
  double min_squeeze = 0.002;  ///< m; the object must be this much thicker than the fully closed gap
};

struct GraspLabel {
  bool collision_free = false;  ///< the gripper at open width does not intersect the object
  bool touching = false;        ///< surface lies between the closing pads
  bool within_pads = false;     ///< both first-touch patches are on the pads
  bool width_ok = false;        ///< width_min + min_squeeze <= contact width <= open width
  bool force_closure = false;   ///< Ferrari-Canny epsilon of the pad patches above the threshold (see epsilon)
  double width = 0;             ///< m, pad gap at contact
  double epsilon = 0;           ///< Ferrari-Canny epsilon; evaluated only when collision_free, width_ok and within_pads (else 0)
  double antipodal_angle = 0;   ///< rad, of the patch centres and mean normals (antipodal for mu >= tan)
  int part_plus = -1, part_minus = -1;  ///< part under each pad
  bool positive() const { return collision_free && touching && within_pads && width_ok && force_closure; }
};

/// Names of the columns labelRow() writes, in order.
const std::vector<std::string>& labelColumns();
/// The label as floats in labelColumns() order, after `kind` (the sampler's grasp kind).
std::vector<float> labelRow(const GraspLabel& l, int kind);

/// Labels the grasp `T_base_grasp` at `open_width`. `collides(T, width)` is the
/// collision check (FCL against the mesh for ground truth, against the cloud
/// at run time); `characteristic_length` (m) scales torques in the wrench space.
GraspLabel labelGrasp(const GripperModel& gripper, const std::function<bool(const Isometry3&, double)>& collides,
                      const SurfacePoints& surface, const Isometry3& T_base_grasp, double open_width,
                      double characteristic_length, const LabelConfig& cfg);

}  // namespace unidiff
