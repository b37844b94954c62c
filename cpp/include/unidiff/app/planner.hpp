#pragma once
// The planning stages after grounding: part-guided (or baseline) diffusion
// on the grounded clouds, then single-arm selection or, for a dual-arm task,
// diffusion per region and pair selection, into a Result. Holds the
// loaded models so that a channel server loads them once.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "unidiff/collision/gripper_collision_model.hpp"
#include "unidiff/common/stage_timer.hpp"
#include "unidiff/config.hpp"
#include "unidiff/diffusion/collision_guard.hpp"
#include "unidiff/energy/grasp_energy.hpp"
#include "unidiff/grounding/grounding.hpp"
#include "unidiff/io/result.hpp"
#include "unidiff/robot/robot_model.hpp"
#include "unidiff/selection/single_arm.hpp"
#include "unidiff/energy/energy_cloud.hpp"

namespace unidiff {

/// A sampled grasp in the base frame with what the stages found about it.
struct SampledGrasp {
  Isometry3 T_base_grasp = Isometry3::Identity();
  double energy = 0;     ///< E(H, 0, P)
  bool on_part = false;  ///< centre lands on Pt
  int region = 0;        ///< dual-arm tasks: 0 the left region, 1 the right (one-arm tasks: 0)
  CandidateFate fate;    ///< the first stage it failed, or how far it got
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

  /// The samples of one target region (part-guided, or unconstrained for the
  /// baselines) in the base frame, and the candidates: those whose pads
  /// have something to squeeze (`squeezed`: squeezes() on the observed
  /// `object`, or for dual-arm tasks on it and its shadow,
  /// DualArmConfig::squeeze_shadow_tilt_deg) and, with
  /// `on_target_only`, whose centre lands on `target` (landsOnPart), each
  /// with the turn about its approach axis that narrows what lies between
  /// its pads (narrowestTurn, Candidate::turn). With a
  /// `table` that the object stands on, sampling keeps the grippers above it
  /// (SupportPlaneGuard, cfg.diffusion.support).
  struct Sampled {
    std::vector<SampledGrasp> all;
    std::vector<Candidate> candidates;  ///< Candidate::sample indexes `all`
    /// Writes each candidate's fate (the selection's, one per candidate) onto its sample.
    void noteFates(const std::vector<CandidateFate>& fates);
    /// Adds another batch of the same region's samples (its candidates' `sample` renumbered).
    void append(Sampled&& more);
    long on_part = 0;
    EnergyCloud target;  ///< the region's Pt as the energy reads it
  };
  /// Turns and moves the candidates between their pads (placeBetweenPads)
  /// without moving one that lands on its region off it.
  Placed place(Sampled& s, const EnergyCloud& P, const CloudCollider& occupied, const std::vector<Eigen::Vector3d>& object,
               const Normalisation& norm, const Camera& camera, const PlannerConfig& cfg) const;
  using SqueezeTest = std::function<bool(const Isometry3& T_base_grasp)>;
  Sampled sample(const EnergyCloud& P, const std::vector<Eigen::Vector3d>& object, const SqueezeTest& squeezed,
                 const Cloud& target, const std::optional<Plane>& table, const Normalisation& norm,
                 const PlannerConfig& cfg, std::uint64_t seed, bool on_target_only,
                 const CollisionGuard* collision) const;
  /// The barrier that keeps samples off the scene around the object and the
  /// camera's `shadow` behind it (nullopt when cfg.diffusion.collision is off
  /// for `dual` or single-arm tasks).
  std::optional<CollisionGuard> collisionGuard(const GroundedScene& g, const std::vector<Eigen::Vector3d>& object,
                                               const Cloud& shadow, const Normalisation& norm,
                                               const PlannerConfig& cfg, bool dual) const;
  GraspResult graspResult(const Candidate& c, const ArmSolution& sol, const Camera& camera,
                          const std::vector<Eigen::Vector3d>& object, int part) const;
  /// Dual-arm tasks: part-guided diffusion on each region (the grounded ones,
  /// or for --method random-regions two random FPS+KNN regions of P), then
  /// selectDualArm (the widest stable pair, or the baseline's lowest-energy one).
  void planDual(const GroundedScene& g, const Camera& camera, const PlannerConfig& cfg, std::uint64_t seed, Result& r,
                StageTimer& timer, std::vector<SampledGrasp>* samples) const;

  GraspEnergy energy_;
  RobotModel robot_;
  GripperCollisionModel collision_model_;
};

}  // namespace unidiff
