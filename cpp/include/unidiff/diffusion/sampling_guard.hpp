#pragma once
// A term added to the learned energy's gradient while Langevin sampling runs:
// a barrier that encodes what the energy, trained on objects alone, cannot
// know about this scene (the table under the object, the points the open
// gripper would crush). All in the energy's normalised frame.
#include "unidiff/energy/grasp_energy.hpp"

namespace unidiff {

class SamplingGuard {
 public:
  virtual ~SamplingGuard() = default;
  /// The barrier B(H); with `grad`, also dB/dphi on the tangent of applyTangent (phi = [dt, dw]).
  virtual float evaluate(const GraspPose& H, PoseTangent* grad) const = 0;
  /// Whether it acts at noise level k (1: coarse, 0: fine).
  virtual bool activeAt(float /*k*/) const { return true; }
};

}  // namespace unidiff
