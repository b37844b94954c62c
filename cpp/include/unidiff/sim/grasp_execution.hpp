#pragma once
// Executing a planned grasp on the simulated Baxter, and judging it.
//
// Every arm starts at neutral, the arms used move (minimum-jerk in joint
// space) to the pre-grasp joints, then to the grasp joints (the approach
// along the grasp frame's +z), close the fingers from open_width with their
// limited force, the hand following its fingers along the closing axis
// (SimConfig::close_follow_max), lift the grasp frame 0.15 m straight up along
// base +z (IK waypoints, SimConfig::lift_step) and hold 2 s; an arm not used
// stays at neutral.
// Success: the target's centre of mass ends at least success_lift (0.10 m)
// above where it rested after the settle phase, and the target touches both
// fingers of every gripper used.
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "unidiff/io/json_file.hpp"
#include "unidiff/robot/gripper.hpp"
#include "unidiff/robot/robot_model.hpp"
#include "unidiff/sim/baxter_multibody.hpp"
#include "unidiff/sim/grasp_plan.hpp"
#include "unidiff/sim/scene_bodies.hpp"
#include "unidiff/sim/scene_truth.hpp"
#include "unidiff/sim/sim_world.hpp"

namespace unidiff {

struct FingerContacts {
  Arm arm = Arm::Left;
  int pos_y = 0;  ///< contact points between the target and the +y finger at the end
  int neg_y = 0;  ///< ... and the -y finger
  double width = 0;  ///< pad gap at the end (m): at the gripper's minimum, the fingers closed on nothing
};

struct SimOutcome {
  static constexpr const char* kType = "unidiffgrasp.sim_outcome";
  static constexpr int kVersion = 1;

  bool success = false;
  double lift_height = 0;          ///< rise of the target's centre of mass at the end (m)
  std::vector<FingerContacts> contacts;  ///< one per gripper used
  /// Where the grasp failed: "close" when the closed fingers did not both
  /// touch the target, "lift" / "hold" when it left a finger during that
  /// phase; "" when both fingers touched it from the close to the end.
  std::string lost_in;
  /// At the end of the approach: how far the grasp frame is from the planned
  /// one (m) and the largest joint error (rad), over the grippers used. The
  /// servos track free motion to well under a millimetre; more means the arm
  /// was blocked (by the table, an object, itself).
  double approach_position_error = 0;
  double approach_joint_error = 0;
  /// What the robot touches at the end of the approach, one "a|b" per touching pair (URDF link names,
  /// "table", "target", "object <i>" for others), sorted: what blocked an arm that stopped short.
  std::vector<std::string> approach_contacts;
  bool lift_ik_solved = false;     ///< the lift's poses were solved (else their best effort was used)
  /// Largest distance (m) of a gripper's commanded grasp frame from the
  /// vertical line it is lifted along (kinematics of the commanded joints).
  double lift_deviation = 0;
  bool via_ik_solved = true;       ///< the via pose above the pre-grasp was solved (else the arm went straight)
  /// Largest displacement of another object's centre of mass (m): what the
  /// arms knocked on the way (the planner checks the gripper at the grasp
  /// pose and the arm's links on the path, not the gripper on the way).
  double others_moved = 0;
  /// Largest move of a hand along its closing axis while the fingers closed
  /// (m; SimConfig::close_follow_max).
  double close_hand_shift = 0;
  double target_moved_in_approach = 0;  ///< m the target's centre of mass moved before the fingers closed
  double target_mass = 0;          ///< kg
  std::size_t target_hulls = 0;    ///< convex pieces of the target's shape
  double sim_seconds = 0;          ///< simulated time (s)
  long steps = 0;                  ///< physics steps
  double wall_seconds = 0;         ///< wall-clock time of execute() (s; the set-up, HACD included, is not in it)
};

Json toJson(const SimOutcome& o);

/// The world, the robot and the scene of one execution.
class GraspSimulation {
 public:
  GraspSimulation(const SceneTruth& scene, const RobotModel& robot, const GripperModel& gripper, const SimConfig& cfg);

  const SceneTruth& scene() const { return scene_; }
  const SimWorld& world() const { return *world_; }
  const BaxterMultiBody& baxter() const { return *baxter_; }
  const SceneBodies& bodies() const { return *bodies_; }

  /// Runs the plan from the neutral pose. `on_frame` (optional) is called
  /// every `frame_interval` s of simulated time, and once at the end.
  /// Call once per GraspSimulation.
  SimOutcome execute(const GraspPlan& plan, const std::function<void(const GraspSimulation&)>& on_frame = {},
                     double frame_interval = 0.1);

 private:
  void step();
  /// SimOutcome::approach_contacts of the current state.
  std::vector<std::string> robotContacts(double max_distance) const;

  const SceneTruth& scene_;
  RobotModel robot_;
  GripperModel gripper_;
  // Declared in this order so that the robot and the scene leave the world before it goes.
  std::unique_ptr<SimWorld> world_;
  std::unique_ptr<BaxterMultiBody> baxter_;
  std::unique_ptr<SceneBodies> bodies_;
};

}  // namespace unidiff
