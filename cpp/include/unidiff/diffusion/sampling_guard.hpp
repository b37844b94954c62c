#pragma once
// A term added to the learned energy's gradient while Langevin sampling runs:
// a barrier that encodes what the energy, trained on objects alone, cannot
// know about this scene (the table under the object, the points the open
// gripper would crush). All in the energy's normalised frame.
#include "unidiff/energy/grasp_energy.hpp"

namespace unidiff {

/// A 6 x 6 matrix on the pose tangent phi = [dt, dw].
using PoseHessian = Eigen::Matrix<float, 6, 6>;

class SamplingGuard {
 public:
  virtual ~SamplingGuard() = default;
  /// The barrier B(H) = weight / 2 * sum_j r_j(H)^2 over its violations r_j > 0; with `grad`, also dB/dphi on
  /// the tangent of applyTangent (phi = [dt, dw]); with `gauss_newton`, also weight * sum_j J_j^T J_j
  /// (J_j = dr_j/dphi), the curvature the sampler's step treats implicitly so that a stiff barrier stays stable.
  virtual float evaluate(const GraspPose& H, PoseTangent* grad, PoseHessian* gauss_newton = nullptr) const = 0;
  /// Whether it acts at noise level k (1: coarse, 0: fine).
  virtual bool activeAt(float /*k*/) const { return true; }
};

}  // namespace unidiff
