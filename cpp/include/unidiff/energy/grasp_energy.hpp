#pragma once
// The grasp energy E(H, k, cloud) and its gradient with respect to the pose
// tangent, computed with Eigen from exported weights (python/energy_export,
// model.py documents the architecture).
//
// Poses and clouds are in the normalised frame of the task (Normalisation).
// The tangent is phi = [dt, dw] for the update t <- t + dt, R <- exp(dw) R
// (world axes, rotation about the grasp origin), as the sampler applies it.
#include <Eigen/Core>
#include <memory>
#include <vector>

#include "unidiff/energy/energy_cloud.hpp"
#include "unidiff/energy/energy_weights.hpp"

namespace unidiff {

struct GraspPose {
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  Eigen::Vector3f t = Eigen::Vector3f::Zero();
};

using PoseTangent = Eigen::Matrix<float, 6, 1>;

/// The pose after the tangent step phi = [dt, dw]: t + dt, exp(dw) R.
GraspPose applyTangent(const GraspPose& H, const PoseTangent& phi);

class GraspEnergy {
 public:
  explicit GraspEnergy(EnergyWeights weights);
  ~GraspEnergy();
  GraspEnergy(GraspEnergy&&) noexcept;
  GraspEnergy& operator=(GraspEnergy&&) noexcept;

  const EnergyModelInfo& info() const { return w_.info; }
  const EnergyWeights& weights() const { return w_; }

  /// Energies of `poses` at noise levels `k` (one per pose, in [0, 1]) on
  /// `cloud`, and their tangent gradients when `gradients` is not null
  /// (resized to poses.size()). Poses go in blocks of kBlock to the OpenMP
  /// threads, each with its own preallocated workspace: per pose the
  /// neighbour search and the point MLP, per block the head as matrix-matrix
  /// products. Not re-entrant: one call at a time per GraspEnergy object.
  void evaluate(const EnergyCloud& cloud, const std::vector<GraspPose>& poses, const std::vector<float>& k,
                std::vector<float>& energies, std::vector<PoseTangent>* gradients) const;
  /// The same with one noise level for all poses.
  void evaluate(const EnergyCloud& cloud, const std::vector<GraspPose>& poses, float k, std::vector<float>& energies,
                std::vector<PoseTangent>* gradients) const;

  /// Neighbour columns (query-point neighbours) processed since construction: the benchmark's work count.
  long neighbourColumns() const;

  /// Grasp centre of a pose (normalised frame).
  Eigen::Vector3f centre(const GraspPose& H) const { return H.R * w_.grasp_centre + H.t; }

 private:
  static constexpr long kBlock = 32;  ///< poses per head evaluation
  struct Workspace;
  void evaluateBlock(const EnergyCloud& cloud, const GraspPose* poses, const float* k, long count, Workspace& ws,
                     float* energies, PoseTangent* grads) const;
  void findNeighbours(const EnergyCloud& cloud, const GraspPose& H, Workspace& ws, long slot) const;
  long pointFeatures(const EnergyCloud& cloud, const GraspPose& H, Workspace& ws, long slot) const;
  void poseGradient(const EnergyCloud& cloud, const GraspPose& H, Workspace& ws, long slot, PoseTangent& grad) const;

  EnergyWeights w_;
  Eigen::Vector3f query_centre_ = Eigen::Vector3f::Zero();  ///< mean of the query points (grasp frame)
  float query_reach_ = 0.0f;  ///< farthest query point from query_centre_, plus the query radius
  mutable std::vector<std::unique_ptr<Workspace>> workspaces_;
};

}  // namespace unidiff
