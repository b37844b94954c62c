#pragma once
// Single-arm selection, robot-aware: of the sampled grasps (base frame), drop
// those whose open gripper collides with the scene cloud (table and other
// objects included) at the grasp or on its approach, then, in order of
// risks, of the pads' contact patches and of increasing E(H, 0, P)
// (selectionOrder), the first one that an arm reaches (IK at the grasp and at the pre-grasp, backed off along
// -z, on one IK branch, with the arm's links clear of the scene on the way;
// both arms tried, the one with the larger joint-limit margin kept).
#include <functional>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "unidiff/collision/arm_collider.hpp"
#include "unidiff/collision/arm_pair.hpp"
#include "unidiff/collision/cloud_collider.hpp"
#include "unidiff/robot/approach_path.hpp"
#include "unidiff/robot/inverse_kinematics.hpp"
#include "unidiff/robot/kinematics.hpp"
#include "unidiff/robot/robot_model.hpp"

namespace unidiff {

/// How placeBetweenPads moves each candidate along its closing axis.
struct PadPlacementConfig {
  double max_shift = 0.015;  ///< m; a candidate moves at most this far (0 = off)
  /// A closing axis within acos(seen_side_cos) of the line to the camera
  /// has one pad on the side the camera saw and the other on the side it
  /// did not, whose depth it cannot know: the seen-side pad is then put
  /// `seen_clearance` from the seen surface, and the rest of the opening
  /// goes to the unseen side (0 = always centre). 0.8 (37 degrees): at 0.5
  /// a top-down grasp across the demo mug's handle, whose both sides the
  /// camera sees from 52 degrees above, counted as one-sided, moved 3 mm and
  /// lost a finger in the lift; Table 2's GSR was 0.50 at 0.5, 0.55 at 0.8.
  double seen_side_cos = 0.8;
  double seen_clearance = 0.006;  ///< m
  /// degrees; before that move, a candidate may turn about its approach axis
  /// (grasp z, through the grasp centre) by at most this much (0 = off), to
  /// where what lies between its pads is narrowest (narrowestTurn): a pinch
  /// across a bar at an angle closes on the bar's corners and twists it out of
  /// the pads (Table 1's pliers: every grasp wider than 40 mm across a 17 to
  /// 22 mm grip failed, 5 of 5), and the energy has learned no rotation about
  /// that axis (README, "The grasp energy"). 90 degrees reaches every way
  /// across (the pads are symmetric under a half turn): Table 1's pliers
  /// lifted 24 of 30 with 90, 22 with 60, 18 without.
  double max_turn_deg = 90;
  double turn_step_deg = 5;  ///< the turns tried are the multiples of this up to max_turn_deg
  /// m; a candidate turns only when that narrows what lies between its pads
  /// by at least this (a round or blob-like part stays as it was sampled).
  double min_narrowing = 0.003;

  /// Throws InputError naming the field when a length or angle is negative
  /// or not finite, or the cosine is outside [0, 1].
  void validate() const;
};

struct SelectionConfig {
  int max_ik_candidates = 24;  ///< IK is tried on at most this many collision-free candidates (in selection order)
  /// m; what lies between the open pads must be this much wider than the
  /// fully closed gap, or the fingers close on it without squeezing (the
  /// labels' width_ok). A mug handle 10 mm thick cannot be held across its
  /// thickness by pads that close to 16 mm.
  double min_squeeze = 0.002;
  /// rad; the pre-grasp's joints may differ from the grasp's by at most this
  /// much (each joint). The approach interpolates joints, and a pre-grasp on
  /// another IK branch (a wrist turned by pi) sweeps the gripper through the
  /// scene or the arm itself instead of moving it 0.10 m along its axis.
  double max_approach_joint_move = 0.8;
  PadPlacementConfig placement;  ///< where candidates sit between their pads (placeBetweenPads)
  /// Part-guided single-arm tasks keep only the samples whose centre lands on
  /// Pt (landsOnPart): guidance puts most there, and a lower-energy grasp on
  /// the mug's body does not do the task (the filter baseline always keeps
  /// only those; the object baseline never does).
  bool on_part_only = true;
  /// Part-guided single-arm: the collision-free candidates are tried in the
  /// order of how many of two risks they run (selectionOrder). (1) Their
  /// centre lies within part_clearance of the rest of the object (P beyond
  /// off_part_gap of Pt): a grasp at a mug handle's root has its centre on
  /// the handle's cloud and a few millimetres from the body, and its pads
  /// hold both. (2) Their open pads lie more than max_hidden_depth behind
  /// the object's visible surface (padsHiddenDepth): within the shadow's
  /// depth (OcclusionShadowConfig::depth, 15 mm, about a handle's
  /// thickness) the scene check has tested the pad against the shadow, but
  /// deeper it has had nothing to test it against, and a kettle handle seen
  /// past the body, or a mug's, puts a pad into the body's unseen far side.
  double part_clearance = 0.012;
  double max_hidden_depth = 0.015;
  /// m^2; among candidates of as many risks, those whose larger pad patch
  /// (largestPatchArea on the dense object cloud, P before down-sampling) is
  /// at least this go first (0 = energy alone). Chosen grasps with a patch of
  /// 3 cm^2 or more lift more often (Table 1, 210 scenes: 84 of 91, against
  /// 81 of 119 below it), and preferring them lifts more: over the same 210
  /// scenes and seeds, part-guided GSR 0.82 with 3e-4 and patch_on_part,
  /// against 0.78 with 0 (11 trials won, 1 lost; exact McNemar p = 0.006;
  /// python -m unidiffgrasp.bench.paired). Single-arm only: ordering each
  /// arm's candidates and then the pairs by it left Table 2 where it was
  /// (GSR 0.51 against 0.52 over 120 scenes, 17 won, 18 lost).
  double min_patch_area = 3e-4;
  /// Part-guided single-arm: when the grasp selection chose runs a risk or
  /// pads a patch smaller than min_patch_area (or none was reachable), up to
  /// this many more batches of samples are drawn (fresh seeds) and the
  /// selection is made again over all of them, stopping at the first
  /// wellPlaced choice; when no batch gives one, the first batch's choice
  /// stands (README, "Another batch when the choice is poor"). Which grasps
  /// of a part pad a large patch the energy leaves to chance (it has learned
  /// no rotation about the approach axis): of the 25 Table 1 scenes whose
  /// choice padded a small patch, 11 failed, and planned with other seeds 9
  /// and 8 of the 25 chose a large one. The first batch uses the run's seed,
  /// so a plan that stops there is what one batch gives. 0 = one batch, as
  /// the baselines always take.
  int extra_rounds = 2;
  /// Measure that patch on the part only (the dense points of P within
  /// off_part_gap of Pt): a pad pressing on a mug's body beside the handle
  /// does not count. Measured on all of P, the order won 12 trials and lost
  /// 5 of the same 210 (GSR 0.81), 4 of the losses mugs whose larger patch
  /// lay on the body and 2 of those off the handle.
  bool patch_on_part = true;
  double hidden_ray_radius = 0.004;  ///< m; a surface point hides what lies within this of its camera ray
  double off_part_gap = 0.004;  ///< m; P points this close to a Pt point count as the part
  ApproachConfig approach;      ///< the via pose and the sampling of the arm's path
  ArmColliderConfig arm_links;  ///< the arm's links against the scene along that path
  /// Per solve. Restarts, not CPU time, bound it, so that the same inputs
  /// give the same plan on any machine and under any load (a sanitizer
  /// build included); an unreachable pose costs its 30 restarts, about 5 ms.
  IkConfig ik = [] {
    IkConfig c;
    c.time_budget_ms = 1e4;
    return c;
  }();
};

/// How far a sampled grasp got through the planner's stages, for
/// `--samples-json` (a person asking why the good-looking samples were not
/// chosen). In stage order; each fate is the first stage the sample failed.
enum class Fate {
  OffTarget,           ///< its centre does not land on its part or region
  NothingToSqueeze,    ///< nothing observed lies between its pads (squeezes)
  AboveEnergy,         ///< dual-arm: E(H,0,P) or E(H,0,Pt_i) not below delta
  Collides,            ///< the open gripper hits the scene (cloud and shadow) at the grasp
  CollidesOnApproach,  ///< ... or on its straight approach from the pre-grasp
  NotTried,            ///< clear, but IK was not tried (enough were found, or the IK budget ran out)
  Unreachable,         ///< no arm reaches it along a clear path (why says how)
  Reachable,           ///< reached, not chosen (dual-arm: offered to the pair stage; single-arm: passed over
                       ///< for the first batch's choice, SelectionConfig::extra_rounds)
  Chosen,
};
const char* toString(Fate f);

/// Fate::Collides or Fate::CollidesOnApproach when the open gripper at
/// `T_base_grasp` meets `scene` there or on its straight approach from the
/// pre-grasp `pregrasp_distance` back (CloudCollider::collidesOnApproach);
/// nullopt when it is clear.
std::optional<Fate> sceneCheck(const CloudCollider& scene, const Isometry3& T_base_grasp, double pregrasp_distance);

struct CandidateFate {
  Fate fate = Fate::NotTried;
  std::string why;  ///< Unreachable: what stopped each arm tried, e.g. "left: path: left_lower_forearm against torso"
};

struct Candidate {
  Isometry3 T_base_grasp = Isometry3::Identity();
  double energy = 0;       ///< E(H, 0, P)
  double energy_part = 0;  ///< E(H, 0, Pt) of its target region (part-guided sampling only)
  /// m; from its centre to the rest of the object (offPartPoints), where that was measured
  double off_part = std::numeric_limits<double>::infinity();
  double pads_hidden = 0;  ///< m; how deep its open pads lie behind the object as the camera saw it (padsHiddenDepth)
  /// m^2; the larger of its pads' first-touch patches (largestPatchArea), where that was measured
  double patch_area = std::numeric_limits<double>::infinity();
  std::size_t sample = 0;  ///< index of the sample it came from (the planner's Sampled::all)
  /// narrowestTurn of its pose, proposed before the scene's collider is built
  /// (which must cover it); placeBetweenPads takes it where it is clear.
  std::optional<Isometry3> turn = std::nullopt;
};

struct ArmSolution {
  Arm arm = Arm::Left;
  ArmJoints q_pregrasp = ArmJoints::Zero(), q_grasp = ArmJoints::Zero();
  ArmJoints q_via = ArmJoints::Zero();  ///< the via pose above the pre-grasp; = q_pregrasp when there is none
  double margin = 0;  ///< joint-limit margin at the grasp (jointLimitMargin)
};

/// The path the simulator moves `sol`'s arm along: neutral -> via -> pre-grasp -> grasp.
ArmMotion executedMotion(const RobotModel& robot, const ArmSolution& sol);

/// `arm` at the grasp and at its pre-grasp (backed off `pregrasp_distance`
/// along -z) on one IK branch: no joint moves more than
/// cfg.max_approach_joint_move between them. The grasp is solved (with
/// restarts) and the pre-grasp by the one attempt seeded there (restarts may
/// land on another branch); when that fails, the other way round. nullopt
/// when neither order gives such a pair. With `arm_links`, also nullopt when
/// a link of the arm meets the scene on the path neutral -> via -> pre-grasp
/// -> grasp (ApproachPath; the hand and gripper base are left out on the
/// last leg, where the gripper check at the grasp covers them).
/// `why`, when given, says what failed: "no IK", "pre-grasp on another IK
/// branch", or "path " and the leg (toString(PathLeg)), then ": " and
/// ArmCollider::hit's answer, e.g. "path to the via pose: gripper pad".
std::optional<ArmSolution> reachWithArm(const RobotModel& robot, KinematicsWorkspace& ws, Arm arm,
                                        const Isometry3& T_base_grasp, double pregrasp_distance,
                                        const SelectionConfig& cfg, const ArmCollider* arm_links = nullptr,
                                        std::string* why = nullptr);

/// The arm that reaches both the grasp and its pre-grasp with the larger
/// joint-limit margin; nullopt when neither does. With `arm_links`, an arm
/// whose path (neutral -> via -> pre-grasp -> grasp) meets the other arm,
/// waiting at neutral, does not reach it (armsMeet): a right forearm
/// crossing to a kettle on the left pushed against the left elbow and
/// stopped 28 cm short (Table 1 scenes beyond the 30 trials, kettle_044).
/// `why` as for reachWithArm, per arm ("left: ...; right: ..."; "path: <link>
/// against <link> (the other arm, at neutral)").
std::optional<ArmSolution> reachGrasp(const RobotModel& robot, KinematicsWorkspace& ws, const Isometry3& T_base_grasp,
                                      double pregrasp_distance, const SelectionConfig& cfg,
                                      const ArmCollider* arm_links = nullptr, std::string* why = nullptr);

struct SingleArmSelection {
  std::optional<std::size_t> chosen;   ///< index into the candidates
  std::optional<ArmSolution> solution;
  long collision_free = 0;             ///< candidates whose open gripper is clear of the scene
  long ik_tried = 0;                   ///< candidates given to IK
  std::vector<CandidateFate> fates;    ///< per candidate
};

/// How many of the two risks `c` runs (SelectionConfig::part_clearance,
/// max_hidden_depth); an unmeasured candidate runs none.
int risks(const Candidate& c, const SelectionConfig& cfg);

/// `c` runs no risk and its larger pad patch is at least min_patch_area: the
/// first tier of selectionOrder.
bool wellPlaced(const Candidate& c, const SelectionConfig& cfg);

/// The order selectSingleArm tries `candidates` in: fewest of the two risks
/// first (SelectionConfig::part_clearance, max_hidden_depth), within that
/// those whose larger pad patch is at least min_patch_area, then by E(H, 0, P).
std::vector<std::size_t> selectionOrder(const std::vector<Candidate>& candidates, const SelectionConfig& cfg);

SingleArmSelection selectSingleArm(const std::vector<Candidate>& candidates, const CloudCollider& scene,
                                   const RobotModel& robot, double pregrasp_distance, const SelectionConfig& cfg,
                                   const ArmCollider* arm_links = nullptr);

/// Makes `first`'s choice (a selection over the first batch of candidates
/// alone, which lead `pool`'s candidates) the choice of `pool` (over every
/// batch, SelectionConfig::extra_rounds): the pool's own choice becomes
/// Reachable, passed over, and the funnel's counts follow the fates, whatever
/// rank the first batch's grasp had in the pool's order. `first` must have a choice.
void standFirstChoice(SingleArmSelection& pool, const SingleArmSelection& first);

/// The least and greatest y (grasp frame, m) of the `points` (base frame) in
/// the closing region of the open gripper (between the pads, within their
/// length and depth); nullopt when no point lies there.
std::optional<std::pair<double, double>> closingSpan(const GripperModel& gripper,
                                                     const std::vector<Eigen::Vector3d>& points,
                                                     const Isometry3& T_base_grasp);

/// The extent (m) of closingSpan; nullopt when no point lies there.
std::optional<double> closingExtent(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& points,
                                    const Isometry3& T_base_grasp);

/// Pad gap the gripper closes to on `points`: closingExtent clamped to the
/// gripper's range; the open width when no point lies there.
double closingWidth(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& points, const Isometry3& T_base_grasp);

/// `T_base_grasp` turned about its approach axis (grasp z, which passes
/// through the grasp centre, so the centre stays where it is) by the multiple
/// of cfg.turn_step_deg within cfg.max_turn_deg that makes the closingExtent of
/// `object` smallest; nullopt when that narrows it by less than
/// cfg.min_narrowing or leaves less than `min_extent` between the pads (the
/// narrowest way across does not squeeze: a turn to a wider way would pinch
/// at an angle again), or when no point lies between the pads.
std::optional<Isometry3> narrowestTurn(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& object,
                                       const Isometry3& T_base_grasp, const PadPlacementConfig& cfg, double min_extent);

/// What placeBetweenPads did: how many candidates took their turn, how many moved.
struct Placed {
  int turned = 0, moved = 0;
};

/// Each candidate first takes its `turn` when it has one and the turned
/// gripper is clear of `occupied` at the grasp and on its approach
/// (sceneCheck); then it is moved along its closing axis (grasp y), when that moves it
/// at most cfg.max_shift and the moved gripper is clear of `occupied` (the
/// scene and the camera's shadow); otherwise it stays. An off-centre grasp
/// has one pad at the surface it saw and the other a few millimetres into
/// the side it did not see. Where the closing axis points at the camera
/// (`camera_centre`, base frame), the pad on the camera's side goes
/// cfg.seen_clearance from the `seen` points between the pads, so that the
/// other pad has all the rest of the opening for the unseen side: a slab
/// pinched across its thickness seen from one face. Otherwise, or when that
/// move is not allowed, what lies between the pads in `occupied` is centred.
/// With `on_target`, a candidate on its target may only move where it still
/// is (a grasp at a handle's root is not moved onto the body). Returns how
/// many turned and how many moved.
Placed placeBetweenPads(std::vector<Candidate>& candidates, const GripperModel& gripper, const CloudCollider& occupied,
                        const std::vector<Eigen::Vector3d>& seen, const Eigen::Vector3d& camera_centre,
                        const PadPlacementConfig& cfg,
                        const std::function<bool(const Isometry3& T_base_grasp)>& on_target = nullptr);

/// The largest hiddenDepth of the open pads' corners and centres behind
/// `surface` seen from `camera_centre`.
double padsHiddenDepth(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& surface,
                       const Eigen::Vector3d& camera_centre, const Isometry3& T_base_grasp, double ray_radius);

/// Whether the fingers squeeze what lies between them: its closingExtent is at
/// least widthMin + min_squeeze.
bool squeezes(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& points, const Isometry3& T_base_grasp,
              double min_squeeze);

/// True when the grasp's closing axis (its y) lies within `max_tilt_deg` of
/// `axis` (unit, either sign); never for max_tilt_deg <= 0.
bool closesWithin(const Isometry3& T_base_grasp, const Eigen::Vector3d& axis, double max_tilt_deg);

/// squeezes() on `seen`, or on `seen_and_shadow` (the seen points and the
/// camera's shadow behind them) when the closing axis (grasp y) lies within
/// `max_tilt_deg` of `up` (unit): a slab seen from above and pinched across
/// its thickness from its edge shows the camera one face. max_tilt_deg 0:
/// `seen` only.
bool squeezesCreditingShadow(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& seen,
                             const std::vector<Eigen::Vector3d>& seen_and_shadow, const Eigen::Vector3d& up,
                             double max_tilt_deg, const Isometry3& T_base_grasp, double min_squeeze);

}  // namespace unidiff
