#pragma once
// Every number of the Bullet simulation in one typed config: the world, the
// robot's servos, the scene's materials, the phases of a grasp execution and
// what counts as success. Defaults are the values the project is judged with.
#include <cstddef>

namespace unidiff {

/// HACD (hierarchical approximate convex decomposition) of an object mesh into
/// the convex hulls Bullet collides with.
struct ConvexDecompositionConfig {
  /// Fewest hulls HACD stops merging at (per connected shell); the
  /// concavity bound, not this, decides the count.
  std::size_t min_clusters = 1;
  /// Largest concavity a merged hull may have, in HACD's normalised units
  /// (HACD scales the mesh so that its bounding box is about `scale` across).
  /// Small enough that a handle's hole (a few cm on a 10 cm mug) stays open:
  /// one hull over the handle would fill the hole. Larger values merge more
  /// and take longer (demo mug, 12k triangles: 0.05 -> 262 hulls in 3.6 s,
  /// 0.1 -> 73 in 9 s on one core).
  double concavity = 0.05;
  /// Size HACD normalises the mesh to before measuring concavity.
  double scale = 1.0;
  /// HACD's compacity weight (alpha): prefers compact clusters.
  double compacity_weight = 0.1;
  /// HACD's volume weight (beta).
  double volume_weight = 0.0;
  /// Vertices per hull at most (Bullet's convex-convex cost grows with them).
  std::size_t max_vertices_per_hull = 64;
  /// A connected shell whose enclosed volume is at least this share of its
  /// convex hull's is taken as that hull, without HACD (a bottle's body, cap
  /// and neck; boxes; cylinders). HACD took 39 s on a 10.7k-triangle bottle
  /// that its hulls describe as well; a mug's body (its cavity) and handle
  /// (its hole) fill far less of their hulls and still go to HACD.
  double convex_shell_fill = 0.9;
  /// Collision margin of each hull (m). Bullet rounds hulls outwards by it;
  /// its default 0.04 m would swell a mug handle by 4 cm.
  double hull_margin = 0.001;
};

struct SimConfig {
  // ---- world -----------------------------------------------------------------
  /// Fixed physics step (s); one solver pass per step, no sub-stepping.
  /// With solver_iterations, how far the contact solution has converged; a
  /// grasp that the true rigid-body mechanics holds slipped out of an
  /// unconverged one. At 1/240 s and 50 iterations (the earlier setting) 8
  /// part-guided Table 1 grasps (runs with several sampler seeds) on light
  /// knife and pliers handles, all in force closure on the true mesh
  /// (friction 0.5), slipped: the object turned about the pad normal or slid
  /// out as it rose; at 1/500 s and 100 iterations 7 of them lift. The
  /// README's "Convergence" table (python -m unidiffgrasp.bench.convergence)
  /// has a whole Table 1 run at several settings. A run takes 2.5 times as
  /// long as at 1/240 s and 50 iterations.
  double time_step = 1.0 / 500.0;
  /// Gravity (m/s^2) along -z of the base frame (the world frame).
  double gravity = 9.81;
  /// Constraint solver iterations per step (see time_step). Bullet's default
  /// 10 lets the test's box mug slip out of the pads on the lift.
  int solver_iterations = 100;

  // ---- robot servos ------------------------------------------------------------
  /// Each joint is a Bullet velocity motor that asks for
  /// v = v_ref + position_gain (q_ref - q) / time_step, its impulse limited
  /// to the joint's effort (URDF: 50 N m shoulder/elbow, 15 N m wrist), on top
  /// of feed-forward gravity compensation as Baxter's own controller does.
  /// position_gain is the share of the position error removed per step.
  double arm_position_gain = 0.05;
  /// Weight of the velocity error term (1 = track v_ref exactly).
  double arm_velocity_gain = 1.0;
  /// Add the joint torques that cancel the robot's own weight (computed each
  /// step from the links' masses and poses), as Baxter's controller does, so
  /// that the servos' effort goes to tracking and the payload. The servos
  /// alone do hold the neutral pose (to 1e-5 rad; 1e-8 with it).
  bool gravity_compensation = true;
  /// Finger motors: the same velocity motor, force-limited to
  /// gripper.json's finger_effort (20 N) so that a closed grasp squeezes with
  /// that force rather than an unbounded one.
  double finger_position_gain = 0.05;

  // ---- materials -----------------------------------------------------------------
  /// Density of the objects (kg/m^3) times the volume their closed mesh
  /// encloses. The procedural meshes model walls (a mug's volume is its
  /// ceramic), so 400 gives light household objects (a 10 cm mug: about 50 g
  /// of wall; a solid 8x8x10 cm box: 256 g). An object whose gt.json entry
  /// has a "shell" (a kettle, meshed closed) is weighed as that wall instead.
  double object_density = 400.0;
  /// Coulomb friction between an object and the table. Object-finger friction
  /// is gripper.json's `friction` (0.8). Bullet multiplies the two bodies'
  /// coefficients, so the bodies get finger 1, object = gripper friction,
  /// table = this / object's, and each pair ends up with the stated value.
  double table_object_friction = 0.5;
  /// Spinning friction of objects (m: torque limit per unit normal force).
  /// The pads are 4.2 x 3.7 cm patches that resist an object's spin about
  /// the pad normal (a mug held by its handle hangs on that torque), which
  /// Bullet's few contact points do not. Calibrated on the test's box mug
  /// (0.27 kg, centre of mass 7 cm from the handle): 0.01 lets it swing out
  /// of the pads during the lift; 0.02 held it only while the arm links
  /// collided with their grandparents (the solver's contact order changed
  /// with that, and it swung to 5 cm); 0.03 holds it (0.148 m of 0.15 m).
  /// (Calibrated at 1/240 s and 50 solver iterations.)
  double object_spinning_friction = 0.05;
  /// Rolling friction between an object and the table or its stand (m:
  /// the lever of the rolling resistance, torque limit per unit normal
  /// force). Round handles are fluted or faceted, and their convex hulls are
  /// not: without it, three Table 1 screwdrivers and a knife rolled 2 to 21
  /// cm from where the generator laid them before any gripper came near,
  /// under all three methods alike. 0.1 mm still let one roll 6 cm; 0.5 mm,
  /// a hard handle on a wooden table, keeps them where they lie. The
  /// fingers' contacts have none (what the box mug was calibrated with).
  double table_rolling_friction = 0.0005;

  // ---- execution phases (s of simulated time) ------------------------------------------
  /// Robot at neutral, objects settling on the table.
  double settle_duration = 0.3;
  /// Neutral -> the via pose (minimum-jerk in joint space): the pre-grasp
  /// pose raised by via_height along base +z, so that the arm comes down onto
  /// the pre-grasp from above instead of sweeping its gripper across the
  /// table and through the objects on its way from neutral.
  double via_duration = 1.5;
  double via_height = 0.15;  ///< m; 0 goes from neutral straight to the pre-grasp
  /// Via pose (or neutral) -> pre-grasp joints.
  double pregrasp_duration = 1.0;
  /// Pre-grasp -> grasp joints (the approach along the grasp frame's +z).
  double approach_duration = 1.0;
  /// Fingers from open_width to closed; the motors then keep squeezing.
  double close_duration = 0.8;
  /// While the fingers close, the hand follows them along its closing axis
  /// (m it may move from the planned grasp; 0: it holds the planned pose).
  /// Baxter's fingers are coupled (the URDF's mimic joint) and its
  /// series-elastic arm yields to them: a parallel gripper squeezes with
  /// equal and opposite finger forces, and when one finger meets the object
  /// first the hand moves until the other one does. The simulator drives the
  /// fingers independently and the arms stiffly, so a finger that met an
  /// object held still (by the table's friction, or by the other arm's
  /// gripper) stopped there while the other closed on nothing. Each
  /// close_follow_interval the hand's target moves by close_follow_gain of
  /// the offset of the fingers' midpoint from the grasp frame's origin
  /// (IK, seeded with the current target).
  double close_follow_max = 0.015;
  double close_follow_gain = 0.3;
  double close_follow_interval = 0.01;
  /// Grasp -> lifted joints.
  double lift_duration = 1.5;
  /// Held still in the air.
  double hold_duration = 2.0;
  /// How far the grasp frame is raised along base +z (m).
  double lift_height = 0.15;
  /// Spacing (m) of the IK waypoints the lift follows, so that the grasp
  /// frame rises on a straight line (0: one joint-space move from the grasp
  /// joints to the lifted ones, whose endpoint bows off the line). Two arms
  /// holding one rigid object must move together: with one joint-space move
  /// each, their grippers' bows differ and wrench the object in the pads.
  double lift_step = 0.01;

  // ---- success ---------------------------------------------------------------------
  /// The target's centre of mass must end at least this far (m) above where
  /// it started ...
  double success_lift = 0.10;
  /// ... and touch both fingers of every gripper used. A contact point counts
  /// when its separation is at most this (m): Bullet keeps manifold points
  /// up to a few cm apart, and resting contacts sit within the collision
  /// margins (about 1 mm) of each other.
  double contact_distance = 0.001;

  // ---- object shapes ----------------------------------------------------------------
  ConvexDecompositionConfig decomposition;
};

}  // namespace unidiff
