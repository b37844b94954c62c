#pragma once
// Dual-arm pair selection, the paper's filter chain made robot-aware. Each
// arm has its own candidates (part-guided samples on its target region). Per
// arm, before any pairing: the energy filter (E(H,0,P) < delta and
// E(H,0,Pt_i) < delta), the open gripper clear of the scene cloud, then IK
// for that arm in order of increasing E(H,0,P) until `pair_candidates`
// reachable grasps are kept (the two arms are pruned in parallel). Pairs of
// the kept grasps are then visited in order of decreasing distance between
// the gripper centres; the first pair whose grippers stay apart (FCL, all
// boxes, wrists included, with the collider's dual clearance), whose arms
// stay apart while they move to their grasps together (armsMeet), and whose four
// pads hold the object in force closure (Ferrari-Canny epsilon over both
// grippers' contact patches on the observed surface) wins: it is the widest
// pair that passes every filter. Pruning to at most pair_candidates^2 pairs
// and visiting them lazily keeps the pair stage to a few hull computations.
#include <cstddef>
#include <optional>
#include <vector>

#include "unidiff/collision/arm_pair.hpp"
#include "unidiff/collision/cloud_collider.hpp"
#include "unidiff/selection/force_closure.hpp"
#include "unidiff/selection/pad_contacts.hpp"
#include "unidiff/selection/single_arm.hpp"
#include "unidiff/selection/stability.hpp"
#include "unidiff/selection/surface_points.hpp"

namespace unidiff {

struct DualArmConfig {
  int samples_per_arm = 96;    ///< N, diffusion samples per target region (the scene checks keep about 1 in 5)
  bool on_region_only = true;  ///< a grasp is kept only when its centre lands on its region (landsOnPart)
  /// deg; a grasp whose closing axis lies within this of the normal of the
  /// table the object stands on counts the camera's shadow behind the object
  /// (ShadowConfig::depth_dual) as something to squeeze (squeezesCreditingShadow),
  /// as the scene check counts it as occupied; 0 = what was seen only. A
  /// slab pinched across its thickness from its edge shows the camera its
  /// top face: the laptop base 24 mm thick, seen from above, spans less than
  /// the closed gap between the pads, and the observed points alone refused
  /// most of the pinches the energy proposes there. Credited at every tilt
  /// (120 Table 2 scenes), the chosen grippers that only the shadow let
  /// through ended with both fingers on the object in 54 of 58 within 45
  /// degrees of vertical but in 24 of 32 beyond, 15 of 21 on basins, whose
  /// GSR fell from 0.83 to 0.67 (README, "Crediting a slab's unseen
  /// thickness"). Single-arm tasks count what was seen only: their shadow
  /// (15 mm) would pass a mug handle 10 mm thick pinched across it.
  double squeeze_shadow_tilt_deg = 45.0;
  /// deg; the pair stage visits first the pairs whose two grippers both
  /// close within this of vertical (base z: a pinch whose lower pad carries
  /// the weight on its face, not by friction), widest first, then the rest,
  /// widest first; 0 = widest first only (the paper's rule). Of the pairs
  /// chosen widest first on Table 2's keyboards and laptops, such pairs
  /// lifted 22 of 24 (13 of 14 on held-out scenes), the others 19 of 33 (16
  /// of 21); visited first, GSR 0.83 -> 0.89 on the 120 scenes, 0.82 ->
  /// 0.89 on 80 held-out ones, 0.85 both on 40 fresh ones (README,
  /// "Upright pinches first").
  double upright_tilt_deg = 45.0;
  double max_energy = -2.0;    ///< delta: both E(H,0,P) and E(H,0,Pt_i) must be below it
  int pair_candidates = 12;    ///< reachable grasps kept per arm for pairing
  int max_ik_candidates = 40;  ///< IK is tried on at most this many grasps per arm
  int baseline_region_points = 150;  ///< points per region of the random FPS+KNN baseline
};

/// What each arm's pruning kept.
struct ArmFunnel {
  long energy_ok = 0;       ///< below delta on P and on the region
  long collision_free = 0;  ///< of those, clear of the scene
  long ik_tried = 0;
  long reachable = 0;       ///< kept for pairing (at most pair_candidates)
  std::vector<CandidateFate> fates;  ///< per candidate (Reachable: offered to the pair stage)
};

/// A grasp offered to the pair stage: its pose, its pads' contacts on the
/// object, and the arm's path to it.
struct PairCandidate {
  Isometry3 T_base_grasp = Isometry3::Identity();
  double energy = 0;              ///< E(H, 0, P)
  std::vector<Contact> contacts;  ///< both pads' patches (findPadContacts), base frame
  std::optional<ArmMotion> motion;  ///< when set (both of a pair), the two arms' links are checked along it
  bool upright = false;  ///< closes within DualArmConfig::upright_tilt_deg of base z (closesWithin)
};

/// The arms' links in the pair stage: checked against each other along the
/// candidates' motions, joint samples at most `sample_step` rad apart.
struct ArmPairCheck {
  const ArmCollider* links = nullptr;
  double sample_step = 0.05;
};

struct PairChoice {
  std::size_t left = 0, right = 0;  ///< indices into the offered left and right grasps
  double epsilon = 0;   ///< Ferrari-Canny epsilon of the four pads
  double distance = 0;  ///< m between the gripper centres
};

struct PairCounts {
  long pairs = 0;                 ///< left x right
  long visited = 0;               ///< visited in order of distance until one passed
  long collision_free = 0;        ///< of the visited, grippers apart (and arms, when checked)
  long arms_meet = 0;             ///< of the visited, grippers apart but arms meeting on the way
};

/// The paper's dual-arm baseline rule: the pair of lowest E_left + E_right
/// whose open grippers are at least `clearance` m apart (no force-closure
/// test, no spread); nullopt when every pair collides. With `arms`, the
/// arms must stay apart too (this is the robot's feasibility, like IK).
std::optional<PairChoice> lowestEnergyPair(const std::vector<PairCandidate>& left, const std::vector<PairCandidate>& right,
                                           const GripperCollisionModel& model, double clearance,
                                           PairCounts* counts = nullptr, const ArmPairCheck& arms = {});

/// The widest pair (distance between the gripper centres) whose open
/// grippers are at least `clearance` m apart and whose contacts are in force
/// closure about `centre` (epsilon > fc.min_epsilon), visiting the pairs of
/// two upright candidates first; nullopt when none is.
std::optional<PairChoice> widestStablePair(const std::vector<PairCandidate>& left, const std::vector<PairCandidate>& right,
                                           const GripperCollisionModel& model, double clearance,
                                           const Eigen::Vector3d& centre, double characteristic_length,
                                           const ForceClosureConfig& fc, PairCounts* counts = nullptr,
                                           const ArmPairCheck& arms = {});

struct DualArmPair {
  std::size_t left = 0, right = 0;  ///< indices into the left and right candidates
  ArmSolution left_solution, right_solution;
  double epsilon = 0;
  double distance = 0;
};

struct DualArmSelection {
  std::optional<DualArmPair> pair;
  ArmFunnel left, right;
  PairCounts pairs;
};

/// `left`/`right`: base-frame candidates of each arm; `object`: P as a
/// surface with normals; `characteristic_length`: m, the torque scale of the
/// wrench hull (about the object's radius).
/// `widest`: the paper's rule (widestStablePair); otherwise the baseline's (lowestEnergyPair).
DualArmSelection selectDualArm(const std::vector<Candidate>& left, const std::vector<Candidate>& right,
                               const CloudCollider& scene, const SurfacePoints& object, double characteristic_length,
                               const RobotModel& robot, double pregrasp_distance, const SelectionConfig& selection,
                               const DualArmConfig& cfg, const StabilityConfig& stability, bool widest = true,
                               const ArmCollider* arm_links = nullptr);

}  // namespace unidiff
