#pragma once
// The planning stages after grounding: part-guided (or baseline) diffusion
// on the grounded clouds, then single-arm selection, into a Result. Holds the
// loaded models so that a channel server loads them once.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "unidiff/collision/gripper_collision_model.hpp"
#include "unidiff/common/stage_timer.hpp"
#include "unidiff/config.hpp"
#include "unidiff/energy/grasp_energy.hpp"
#include "unidiff/grounding/grounding.hpp"
#include "unidiff/io/result.hpp"
#include "unidiff/robot/robot_model.hpp"

namespace unidiff {

/// A sampled grasp in the base frame with what the stages found about it.
struct SampledGrasp {
  Isometry3 T_base_grasp = Isometry3::Identity();
  double energy = 0;     ///< E(H, 0, P)
  bool on_part = false;  ///< centre lands on Pt
};

class GraspPlanner {
 public:
  /// Loads the energy weights (`weights`, or the shipped file when empty),
  /// the robot and the gripper; a missing or bad file is an InputError.
  explicit GraspPlanner(const std::filesystem::path& weights = {});

  const GraspEnergy& energy() const { return energy_; }
  const GripperModel& gripper() const { return collision_model_.gripper(); }

  /// Fills r.grasps, r.status/reason, r.candidates and timing for the
  /// grounded scene; `samples` receives every sampled grasp (for rendering
  /// and statistics).
  void plan(const GroundedScene& g, const Camera& camera, const PlannerConfig& cfg, std::uint64_t seed, Result& r,
            StageTimer& timer, std::vector<SampledGrasp>* samples = nullptr) const;

 private:
  GraspPlanner(const std::filesystem::path& weights, GripperModel gripper);

  GraspEnergy energy_;
  RobotModel robot_;
  GripperCollisionModel collision_model_;
};

}  // namespace unidiff
