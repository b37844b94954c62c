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
  /// Gripper points are pushed up until this far (m) above the plane. With
  /// 3 mm, grippers resting on the barrier still meet the noisy table points
  /// in the scene check: on Table 1's pliers_001, 1 of 128 samples passed
  /// it, against 8 with 5 mm and 17 with 6 mm. Higher lifts the pads off
  /// low parts: on the 15 mm flat bar of test_diffusion, 39 of 96 samples
  /// grasp it with 3 mm, 32 with 5 mm and 5 with 6 mm.
  double margin_m = 0.005;
  /// Stiffness per normalised unit^2 (the energy's 0.1 m). The sampler takes
  /// the barrier's curvature implicitly, so any stiffness is stable; where
  /// the energy presses a gripper down with gradient g (about 100 per unit),
  /// it rests g / weight below the margin: 0.1 mm at 10^4, against 2.5 mm
  /// at the 400 an explicit step allowed.
  float weight = 10000.0f;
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
  Eigen::Matrix3Xf points_;  ///< grasp frame, normalised units
};

}  // namespace unidiff
