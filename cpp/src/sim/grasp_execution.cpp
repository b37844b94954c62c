#include "unidiff/sim/grasp_execution.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <BulletDynamics/Dynamics/btRigidBody.h>

#include "unidiff/robot/cartesian_path.hpp"
#include "unidiff/robot/inverse_kinematics.hpp"
#include "unidiff/robot/kinematics.hpp"

namespace unidiff {

namespace {

/// Minimum-jerk profile: position s and rate ds/dt at time t of a move lasting T.
std::pair<double, double> minimumJerk(double t, double T) {
  const double u = std::clamp(t / T, 0.0, 1.0);
  const double s = u * u * u * (10 - 15 * u + 6 * u * u);
  const double ds = 30 * u * u * (1 - u) * (1 - u) / T;
  return {s, ds};
}

/// An arm's joints over a phase: a smooth curve through evenly timed waypoints (alongWaypoints; two for a
/// joint-space move).
struct ArmMove {
  std::vector<ArmJoints> points;
};

}  // namespace

Json toJson(const SimOutcome& o) {
  Json contacts = Json::array();
  for (const FingerContacts& c : o.contacts) contacts.push_back({{"arm", armName(c.arm)}, {"finger_pos_y", c.pos_y}, {"finger_neg_y", c.neg_y}, {"width", c.width}});
  return {{"type", SimOutcome::kType},
          {"version", SimOutcome::kVersion},
          {"success", o.success},
          {"lift_height", o.lift_height},
          {"finger_contacts", contacts},
          {"lost_in", o.lost_in.empty() ? Json(nullptr) : Json(o.lost_in)},
          {"approach_position_error", o.approach_position_error},
          {"approach_joint_error", o.approach_joint_error},
          {"approach_contacts", o.approach_contacts},
          {"lift_ik_solved", o.lift_ik_solved},
          {"lift_deviation", o.lift_deviation},
          {"via_ik_solved", o.via_ik_solved},
          {"others_moved", o.others_moved},
          {"close_hand_shift", o.close_hand_shift},
          {"target_moved_in_approach", o.target_moved_in_approach},
          {"target_mass", o.target_mass},
          {"target_hulls", o.target_hulls},
          {"sim_seconds", o.sim_seconds},
          {"steps", o.steps},
          {"wall_seconds", o.wall_seconds}};
}

GraspSimulation::GraspSimulation(const SceneTruth& scene, const RobotModel& robot, const GripperModel& gripper,
                                 const SimConfig& cfg)
    : scene_(scene),
      robot_(robot),
      gripper_(gripper),
      world_(std::make_unique<SimWorld>(cfg)),
      baxter_(std::make_unique<BaxterMultiBody>(*world_, robot, gripper)),
      bodies_(std::make_unique<SceneBodies>(*world_, scene, gripper.friction())) {}

void GraspSimulation::step() {
  baxter_->applyGravityCompensation();
  world_->step();
}

std::vector<std::string> GraspSimulation::robotContacts(double max_distance) const {
  auto name = [&](const btCollisionObject* c) {
    if (std::string link = baxter_->linkName(c); !link.empty()) return link;
    if (c == bodies_->table()) return std::string("table");
    for (std::size_t i = 0; i < bodies_->objects().size(); ++i) {
      if (c == bodies_->objects()[i].body) return i == scene_.target ? std::string("target") : "object " + std::to_string(i);
    }
    return std::string("?");
  };
  std::vector<std::string> out;
  for (const auto& [a, b] : world_->touchingPairs(max_distance)) {
    if (baxter_->linkName(a).empty() && baxter_->linkName(b).empty()) continue;  // not the robot's
    std::string na = name(a), nb = name(b);
    if (nb < na) std::swap(na, nb);
    out.push_back(na + "|" + nb);
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

SimOutcome GraspSimulation::execute(const GraspPlan& plan, const std::function<void(const GraspSimulation&)>& on_frame,
                                    double frame_interval) {
  const auto wall_start = std::chrono::steady_clock::now();
  const SimConfig& cfg = world_->config();
  const btRigidBody* target = bodies_->objects()[scene_.target].body;
  SimOutcome out;
  out.target_mass = bodies_->objects()[scene_.target].mass;
  out.target_hulls = bodies_->objects()[scene_.target].pieces;

  const long frame_every = std::max(1L, std::lround(frame_interval / cfg.time_step));
  auto advance = [&] {
    step();
    if (on_frame && world_->steps() % frame_every == 0) on_frame(*this);
  };
  auto holding = [&] {
    for (const ArmGrasp& g : plan.grasps) {
      for (const int side : {1, -1}) {
        if (world_->contactPoints(baxter_->finger(g.arm, side), target, cfg.contact_distance) == 0) return false;
      }
    }
    return true;
  };
  // Moves every used arm along `moves` and the fingers along `width(t)` over
  // `duration`, calling `before_step(i)` (if given, where it may change the
  // moves) before each step i = 1, 2, ...; from `check` on, notes the phase in
  // which the grasp is lost.
  auto phase = [&](const char* name, double duration, const std::vector<ArmMove>& moves,
                   const std::function<std::pair<double, double>(std::size_t, double)>& width, bool check,
                   const std::function<void(long)>& before_step = {}) {
    const long steps = std::lround(duration / cfg.time_step);
    for (long i = 1; i <= steps; ++i) {
      if (before_step) before_step(i);
      const double t = static_cast<double>(i) * cfg.time_step;
      const auto [s, ds] = minimumJerk(t, duration);
      for (std::size_t k = 0; k < plan.grasps.size(); ++k) {
        const Arm arm = plan.grasps[k].arm;
        const auto [q, dq_ds] = alongWaypoints(moves[k].points, s);
        baxter_->setArmTarget(arm, q, ds * dq_ds);
        const auto [w, w_rate] = width(k, t);
        baxter_->setGripperTarget(arm, w, w_rate);
      }
      advance();
      if (check && out.lost_in.empty() && !holding()) out.lost_in = name;
    }
  };
  auto openAt = [&](std::size_t k, double) { return std::pair<double, double>(plan.grasps[k].open_width, 0.0); };
  auto closed = [&](std::size_t, double) { return std::pair<double, double>(gripper_.widthMin(), 0.0); };

  // ---- settle at neutral with the grippers at their approach opening
  for (const ArmGrasp& g : plan.grasps) baxter_->resetGripper(g.arm, g.open_width);
  for (long i = std::lround(cfg.settle_duration / cfg.time_step); i > 0; --i) advance();
  const btVector3 target_start = target->getCenterOfMassPosition();
  const double start_z = target_start.z();
  std::vector<btVector3> others_start;
  for (const auto& o : bodies_->objects()) others_start.push_back(o.body->getCenterOfMassPosition());

  // IK for a pose of `g`'s grasp frame raised by `height` along base z, seeded with `seed`; its best
  // effort when not solved (noted in `solved`).
  KinematicsWorkspace ws(robot_);
  IkConfig ik;
  ik.time_budget_ms = 1e4;  // restarts, not time, bound the solve: the outcome must reproduce
  auto raised = [&](const ArmGrasp& g, const Isometry3& T_base, double height, const ArmJoints& seed, bool& solved) {
    Isometry3 T = T_base;
    T.translation().z() += height;
    const IkResult r = solveIk(robot_, ws, g.arm, T, ik, &seed);
    solved = solved && r.solved();
    return r.q;
  };

  std::vector<ArmMove> to_via, to_pregrasp, approach;
  bool via_phase = cfg.via_height > 0;
  for (const ArmGrasp& g : plan.grasps) {
    const ArmJoints start = robot_.neutral(g.arm);
    ArmJoints via = start;  // no via pose: wait, then go straight to the pre-grasp
    if (g.via) {            // the planner's, along whose path it checked the arm
      via = *g.via;
      via_phase = true;
    } else if (cfg.via_height > 0) {
      bool solved = true;
      const ArmJoints q = raised(g, g.T_base_grasp * Isometry3(Eigen::Translation3d(0, 0, -gripper_.pregraspDistance())),
                                 cfg.via_height, g.pregrasp, solved);
      if (solved) via = q;
      out.via_ik_solved = out.via_ik_solved && solved;
    }
    to_via.push_back({{start, via}});
    to_pregrasp.push_back({{via, g.pregrasp}});
    approach.push_back({{g.pregrasp, g.grasp}});
  }
  if (via_phase) phase("via", cfg.via_duration, to_via, openAt, false);
  phase("pregrasp", cfg.pregrasp_duration, to_pregrasp, openAt, false);
  phase("approach", cfg.approach_duration, approach, openAt, false);
  for (const ArmGrasp& g : plan.grasps) {
    const Isometry3 at = baxter_->linkPose(robot_.tipLink(g.arm));
    out.approach_position_error = std::max(out.approach_position_error, (at.translation() - g.T_base_grasp.translation()).norm());
    out.approach_joint_error = std::max(out.approach_joint_error, (baxter_->armJoints(g.arm) - g.grasp).cwiseAbs().maxCoeff());
  }
  out.approach_contacts = robotContacts(cfg.contact_distance);
  out.target_moved_in_approach = static_cast<double>((target->getCenterOfMassPosition() - target_start).length());
  // Close along a minimum-jerk ramp to fully closed: the object, not the
  // target, stops the fingers, which then squeeze with their force limit.
  // The hand follows its fingers along the closing axis (close_follow_*):
  // grasp k's frame shifted by shift[k] along its y, solved by IK from the
  // current target, is what the arm holds.
  std::vector<double> shift(plan.grasps.size(), 0.0);
  auto shifted = [&](std::size_t k, double by) { return plan.grasps[k].T_base_grasp * Isometry3(Eigen::Translation3d(0, by, 0)); };
  std::vector<ArmMove> closing;
  for (const ArmGrasp& g : plan.grasps) closing.push_back({{g.grasp, g.grasp}});
  const long follow_every = std::max(1L, std::lround(cfg.close_follow_interval / cfg.time_step));
  auto follow = [&](long i) {
    if (!(cfg.close_follow_max > 0) || i % follow_every != 0) return;
    for (std::size_t k = 0; k < plan.grasps.size(); ++k) {
      const Arm arm = plan.grasps[k].arm;
      const double midpoint = (baxter_->fingerOpening(arm, 1) - baxter_->fingerOpening(arm, -1)) / 2;
      const double next = std::clamp(shift[k] + cfg.close_follow_gain * midpoint, -cfg.close_follow_max, cfg.close_follow_max);
      if (const IkResult r = solveIk(robot_, ws, arm, shifted(k, next), ik, &closing[k].points.front()); r.solved()) {
        shift[k] = next;
        closing[k].points = {r.q, r.q};
      }
    }
  };
  phase("close", cfg.close_duration, closing,
        [&](std::size_t k, double t) {
          const auto [s, ds] = minimumJerk(t, cfg.close_duration);
          const double span = gripper_.widthMin() - plan.grasps[k].open_width;
          return std::pair<double, double>(plan.grasps[k].open_width + s * span, ds * span);
        },
        false, follow);
  for (const double d : shift) out.close_hand_shift = std::max(out.close_hand_shift, std::abs(d));
  if (!holding()) out.lost_in = "close";

  // ---- lift: the grasp frame raised along base z on a straight line (IK waypoints
  // lift_step apart, seeded with the grasp joints), or in one joint-space move
  std::vector<ArmMove> lift, held;
  out.lift_ik_solved = true;
  for (std::size_t k = 0; k < plan.grasps.size(); ++k) {
    const ArmGrasp& g = plan.grasps[k];
    const Eigen::Vector3d up(0, 0, cfg.lift_height);
    const Isometry3 T_closed = shifted(k, shift[k]);
    const ArmJoints& q_closed = closing[k].points.front();
    std::vector<ArmJoints> points;
    if (cfg.lift_step > 0) {
      CartesianPath path = cartesianPath(robot_, ws, g.arm, T_closed, q_closed, up, cfg.lift_step, ik);
      out.lift_ik_solved = out.lift_ik_solved && path.solved;
      points = std::move(path.waypoints);
    } else {
      points = {q_closed, raised(g, T_closed, cfg.lift_height, q_closed, out.lift_ik_solved)};
    }
    const Eigen::Vector3d from = T_closed.translation();
    out.lift_deviation = std::max(out.lift_deviation, deviationFromLine(robot_, ws, g.arm, points, from, from + up));
    held.push_back({{points.back(), points.back()}});
    lift.push_back({std::move(points)});
  }
  phase("lift", cfg.lift_duration, lift, closed, true);
  phase("hold", cfg.hold_duration, held, closed, true);

  out.lift_height = target->getCenterOfMassPosition().z() - start_z;
  for (std::size_t i = 0; i < others_start.size(); ++i) {
    if (i == scene_.target) continue;
    const btVector3 moved = bodies_->objects()[i].body->getCenterOfMassPosition() - others_start[i];
    out.others_moved = std::max(out.others_moved, static_cast<double>(moved.length()));
  }
  for (const ArmGrasp& g : plan.grasps) {
    out.contacts.push_back({g.arm, world_->contactPoints(baxter_->finger(g.arm, 1), target, cfg.contact_distance),
                            world_->contactPoints(baxter_->finger(g.arm, -1), target, cfg.contact_distance),
                            baxter_->gripperWidth(g.arm)});
  }
  bool touching = true;
  for (const FingerContacts& c : out.contacts) touching = touching && c.pos_y > 0 && c.neg_y > 0;
  out.success = out.lift_height >= cfg.success_lift && touching;
  out.sim_seconds = world_->time();
  out.steps = world_->steps();
  if (on_frame) on_frame(*this);
  out.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return out;
}

}  // namespace unidiff
