#pragma once
// A barrier that keeps the open gripper's boxes off the points it would hit:
// the object cloud P, the camera's shadow behind it, the scene around it. The
// learned energy has low basins where a pad or a finger sits a few
// millimetres inside the surface (it reads local geometry at its query points
// only, and was trained with 2 mm of pose noise at its finest level), and the
// scene check then drops those samples; following this barrier during the
// fine end of annealing and the refinement moves them out instead:
//   B(H) = weight / 2 * sum_{p, boxes} depth(p, box)^2
// with depth the distance from p to the nearest face of the box grown by the
// margin (0 outside it). Normalised frame, like the energy.
#include <Eigen/Core>
#include <vector>

#include "unidiff/diffusion/sampling_guard.hpp"
#include "unidiff/energy/energy_cloud.hpp"
#include "unidiff/robot/gripper.hpp"

namespace unidiff {

struct CollisionGuardConfig {
  /// The tasks it steers. Dual-arm: candidates were scarce (on a keyboard 5
  /// of 96 samples per arm cleared the scene check), and with it Table 2's
  /// GSR rose from 0.35 to 0.50. Single-arm: more candidates survive, the
  /// lowest energy among them slips more often, and Table 1's GSR fell from
  /// 0.71 to 0.54, so it is off there.
  bool single_arm = false;
  bool dual_arm = true;
  double margin_m = 0.001;  ///< m; the boxes are grown by this
  /// Stiffness per normalised unit^2, as the support plane's: a pad 3 mm
  /// inside the surface costs about 0.2 per point it holds.
  float weight = 400.0f;
  /// It acts from this noise level down (and in the refinement): at coarse
  /// levels samples are still finding the object.
  float k_max = 0.3f;
};

class CollisionGuard : public SamplingGuard {
 public:
  /// `points_m`: what the gripper must not hold (base frame, metres);
  /// `norm` to the energy's units.
  CollisionGuard(const std::vector<Eigen::Vector3d>& points_m, const GripperModel& gripper, const Normalisation& norm,
                 const CollisionGuardConfig& cfg);

  /// Reports no Gauss-Newton curvature, so the sampler steps this barrier explicitly: stepped implicitly (tried),
  /// it left grippers resting against the noisy points, and the scene check dropped more of them.
  float evaluate(const GraspPose& H, PoseTangent* grad, PoseHessian* gauss_newton = nullptr) const override;
  bool activeAt(float k) const override { return k <= k_max_; }

  /// How many points lie inside the grown boxes at H.
  int pointsInside(const GraspPose& H) const;

 private:
  struct Box {
    Eigen::Vector3f centre, half;  ///< grasp frame, normalised units, grown by the margin
  };
  /// Calls visit(column, box, depth, axis, sign) for every point (column of
  /// points_) inside a box.
  template <class Visit>
  void forEachInside(const GraspPose& H, Visit visit) const;

  std::vector<Box> boxes_;
  float weight_ = 0, k_max_ = 0;
  // The points sorted into a uniform grid of cubic cells (normalised units),
  // so a box tests only the points in the cells its world bounding box
  // covers: the gripper spans 37 cm from the fingertips to the wrist, and
  // testing every point against every box was 17% of the demo pot's plan.
  float cell_ = 0;
  Eigen::Vector3f grid_min_ = Eigen::Vector3f::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  std::vector<int> cell_start_;  ///< points of cell c: columns [cell_start_[c], cell_start_[c + 1]) of points_
  Eigen::Matrix3Xf points_;      ///< normalised units, in cell order
  std::vector<int> given_order_;  ///< index of each column of points_ among the points as given
};

}  // namespace unidiff
