#pragma once
// A barrier that keeps the sampled grippers above the surface the object
// rests on. The learned energy only ever saw objects alone, so for an object
// lying flat (a knife, pliers, a pan's handle) it is as happy with a finger
// under the object, through the table, as above it; the scene check then
// rejects every such sample. Added to the energy's gradient during Langevin
// sampling (every method, so the baselines get it too), it steers samples
// off the plane instead:
//   B(H) = weight / 2 * sum_j relu(margin - (n . (R q_j + t) + d))^2
// over gripper points q_j (grasp frame), with the plane n . x + d = 0 and n
// pointing into free space. All in the energy's normalised frame.
#include <Eigen/Core>
#include <vector>

#include "unidiff/common/transform.hpp"
#include "unidiff/energy/energy_cloud.hpp"
#include "unidiff/diffusion/sampling_guard.hpp"
#include "unidiff/energy/grasp_energy.hpp"
#include "unidiff/robot/gripper.hpp"

namespace unidiff {

struct SupportPlaneConfig {
  bool enabled = true;
  double margin_m = 0.003;  ///< gripper points are pushed up until this far (m) above the plane
  /// Stiffness per normalised unit^2 (the energy's 0.1 m): a finger 1 cm
  /// through the plane costs about as much as the whole learned energy range.
  float weight = 400.0f;
  /// Whether the sampler takes the barrier's curvature implicitly (it then
  /// reports its Gauss-Newton matrix). An explicit step overshoots once c/2
  /// times the curvature passes 2, which at 400 it does at every noise level
  /// (0.8 per corner inside at k = 0): grippers bounce through the plane
  /// rather than rest on it. Stepped implicitly, any stiffness is stable
  /// (where the energy presses a gripper down with gradient g, it rests
  /// g / weight below the margin). That rescued the 40 mm energy the README
  /// tried (with weight 10^4 and margin 6 mm), but with the shipped energy
  /// it lowered Table 1's GSR from 0.82 to 0.78 (23 trials lost, 13 won,
  /// weight 10^4, margin 5 mm), so it is off.
  bool implicit = false;
};

class SupportPlaneGuard : public SamplingGuard {
 public:
  /// The plane n . x + d = 0 (base frame, metres, n towards free space), the
  /// gripper's collision-box corners (open) and `norm` to the energy's units.
  SupportPlaneGuard(const Eigen::Vector3d& normal, double offset, const GripperModel& gripper,
                    const Normalisation& norm, const SupportPlaneConfig& cfg);

  float evaluate(const GraspPose& H, PoseTangent* grad, PoseHessian* gauss_newton = nullptr) const override;

  /// Smallest signed height (normalised units) of a gripper point above the plane.
  float clearance(const GraspPose& H) const;

 private:
  Eigen::Vector3f n_;
  float d_ = 0, margin_ = 0, weight_ = 0;
  bool implicit_ = false;
  Eigen::Matrix3Xf points_;  ///< grasp frame, normalised units
};

}  // namespace unidiff
