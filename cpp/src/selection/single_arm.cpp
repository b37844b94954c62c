#include "unidiff/selection/single_arm.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>
#include <utility>

#include "unidiff/collision/occlusion_shadow.hpp"
#include "unidiff/common/error.hpp"

namespace unidiff {

const char* toString(Fate f) {
  switch (f) {
    case Fate::OffTarget: return "off_target";
    case Fate::NothingToSqueeze: return "nothing_to_squeeze";
    case Fate::AboveEnergy: return "above_energy_threshold";
    case Fate::Collides: return "collides";
    case Fate::CollidesOnApproach: return "collides_on_approach";
    case Fate::NotTried: return "ik_not_tried";
    case Fate::Unreachable: return "unreachable";
    case Fate::Reachable: return "reachable";
    case Fate::Chosen: return "chosen";
  }
  return "?";
}

std::optional<Fate> sceneCheck(const CloudCollider& scene, const Isometry3& T_base_grasp, double pregrasp_distance) {
  const double open = scene.model().gripper().widthMax();
  if (!scene.collidesOnApproach(T_base_grasp, open, pregrasp_distance, scene.config().approach_step)) return std::nullopt;
  return scene.collides(T_base_grasp, open) ? Fate::Collides : Fate::CollidesOnApproach;
}

std::optional<ArmSolution> reachWithArm(const RobotModel& robot, KinematicsWorkspace& ws, Arm arm,
                                        const Isometry3& T_base_grasp, double pregrasp_distance,
                                        const SelectionConfig& cfg, const ArmCollider* arm_links, std::string* why) {
  const Isometry3 T_pre = T_base_grasp * Isometry3(Eigen::Translation3d(0, 0, -pregrasp_distance));
  IkConfig seeded_only = cfg.ik;
  seeded_only.max_restarts = 0;
  bool solved_one = false;  // some order solved its first end
  // One end solved with restarts, the other with the single attempt seeded
  // there: both on one IK branch, or nullopt.
  auto pair = [&](const Isometry3& T_first, const Isometry3& T_second) -> std::optional<std::pair<ArmJoints, ArmJoints>> {
    const IkResult first = solveIk(robot, ws, arm, T_first, cfg.ik);
    if (!first.solved()) return std::nullopt;
    solved_one = true;
    const IkResult second = solveIk(robot, ws, arm, T_second, seeded_only, &first.q);
    if (!second.solved() || (second.q - first.q).cwiseAbs().maxCoeff() > cfg.max_approach_joint_move) return std::nullopt;
    return std::make_pair(first.q, second.q);
  };
  ApproachPath path;
  path.start = robot.neutral(arm);
  if (const auto gp = pair(T_base_grasp, T_pre)) {
    std::tie(path.grasp, path.pregrasp) = *gp;
  } else if (const auto pg = pair(T_pre, T_base_grasp)) {  // the grasp's branch did not reach back: start at the pre-grasp
    std::tie(path.pregrasp, path.grasp) = *pg;
  } else {
    if (why) *why = solved_one ? "pre-grasp on another IK branch" : "no IK";
    return std::nullopt;
  }
  path.via = solveVia(robot, ws, arm, T_pre, path.pregrasp, cfg.approach, cfg.ik);
  if (arm_links) {
    std::optional<std::string> hit;
    PathLeg hit_leg = PathLeg::ToVia;
    walkPath(path, cfg.approach, [&](const ArmJoints& q, PathLeg leg) {
      hit = arm_links->hit(arm, q, leg == PathLeg::Approach);
      hit_leg = leg;
      return !hit;
    });
    if (hit) {
      if (why) *why = std::string("path ") + toString(hit_leg) + ": " + *hit;
      return std::nullopt;
    }
  }
  const double margin = std::min(jointLimitMargin(robot, arm, path.grasp), jointLimitMargin(robot, arm, path.pregrasp));
  return ArmSolution{arm, path.pregrasp, path.grasp, path.via ? *path.via : path.pregrasp, margin};
}

ArmMotion executedMotion(const RobotModel& robot, const ArmSolution& sol) {
  return {sol.arm, robot.neutral(sol.arm), sol.q_via, sol.q_pregrasp, sol.q_grasp};
}

std::optional<ArmSolution> reachGrasp(const RobotModel& robot, KinematicsWorkspace& ws, const Isometry3& T_base_grasp,
                                      double pregrasp_distance, const SelectionConfig& cfg, const ArmCollider* arm_links,
                                      std::string* why) {
  std::optional<ArmSolution> best;
  if (why) why->clear();
  for (Arm arm : {Arm::Left, Arm::Right}) {
    std::string arm_why;
    auto sol = reachWithArm(robot, ws, arm, T_base_grasp, pregrasp_distance, cfg, arm_links, why ? &arm_why : nullptr);
    if (sol && arm_links) {  // the other arm waits at neutral, where the simulator keeps it
      const Arm other = arm == Arm::Left ? Arm::Right : Arm::Left;
      const ArmJoints rest = robot.neutral(other);
      if (const auto meet = armsMeet(*arm_links, executedMotion(robot, *sol), ArmMotion{other, rest, rest, rest, rest})) {
        arm_why = "path: " + *meet + " (the other arm, at neutral)";
        sol.reset();
      }
    }
    if (sol && (!best || sol->margin > best->margin)) best = sol;
    if (!sol && why) *why += std::string(why->empty() ? "" : "; ") + armName(arm) + ": " + arm_why;
  }
  return best;
}

int risks(const Candidate& c, const SelectionConfig& cfg) {
  return int(!(c.off_part >= cfg.part_clearance)) + int(!(c.pads_hidden <= cfg.max_hidden_depth));
}

bool wellPlaced(const Candidate& c, const SelectionConfig& cfg) {
  return risks(c, cfg) == 0 && c.patch_area >= cfg.min_patch_area;
}

std::vector<std::size_t> selectionOrder(const std::vector<Candidate>& candidates, const SelectionConfig& cfg) {
  std::vector<std::size_t> order(candidates.size());
  std::iota(order.begin(), order.end(), 0);
  const auto key = [&](std::size_t i) {
    const Candidate& c = candidates[i];
    return std::make_tuple(risks(c, cfg), !(c.patch_area >= cfg.min_patch_area), c.energy);
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  return order;
}

namespace {

/// The funnel's counts of `sel` from its fates (stages in Fate's order).
void countFunnel(SingleArmSelection& sel) {
  const auto past = [&](Fate stage) {
    return static_cast<long>(std::count_if(sel.fates.begin(), sel.fates.end(),
                                           [&](const CandidateFate& f) { return f.fate >= stage; }));
  };
  sel.collision_free = past(Fate::NotTried);
  sel.ik_tried = past(Fate::Unreachable);
}

}  // namespace

SingleArmSelection selectSingleArm(const std::vector<Candidate>& candidates, const CloudCollider& scene,
                                   const RobotModel& robot, double pregrasp_distance, const SelectionConfig& cfg,
                                   const ArmCollider* arm_links) {
  SingleArmSelection out;
  out.fates.resize(candidates.size());
  std::vector<std::size_t> clear;
  for (std::size_t i : selectionOrder(candidates, cfg)) {
    if (const auto hit = sceneCheck(scene, candidates[i].T_base_grasp, pregrasp_distance)) {
      out.fates[i].fate = *hit;
    } else {
      clear.push_back(i);
    }
  }
  KinematicsWorkspace ws(robot);
  int tried = 0;
  for (std::size_t i : clear) {
    if (tried++ >= cfg.max_ik_candidates) break;
    CandidateFate& f = out.fates[i];
    if (auto sol = reachGrasp(robot, ws, candidates[i].T_base_grasp, pregrasp_distance, cfg, arm_links, &f.why)) {
      f = {Fate::Chosen, {}};
      out.chosen = i;
      out.solution = sol;
      break;
    }
    f.fate = Fate::Unreachable;
  }
  countFunnel(out);
  return out;
}

void standFirstChoice(SingleArmSelection& pool, const SingleArmSelection& first) {
  if (pool.chosen) pool.fates[*pool.chosen].fate = Fate::Reachable;
  pool.fates[*first.chosen] = first.fates[*first.chosen];
  pool.chosen = first.chosen;
  pool.solution = first.solution;
  countFunnel(pool);
}

std::optional<std::pair<double, double>> closingSpan(const GripperModel& gripper,
                                                     const std::vector<Eigen::Vector3d>& points,
                                                     const Isometry3& T_base_grasp) {
  const Eigen::AlignedBox3d region = gripper.closingRegion();
  const Isometry3 T_grasp_base = T_base_grasp.inverse();
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = T_grasp_base * p;
    if (!region.contains(q)) continue;
    lo = std::min(lo, q.y());
    hi = std::max(hi, q.y());
  }
  if (!(hi >= lo)) return std::nullopt;
  return std::make_pair(lo, hi);
}

std::optional<double> closingExtent(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& points,
                                    const Isometry3& T_base_grasp) {
  const auto span = closingSpan(gripper, points, T_base_grasp);
  if (!span) return std::nullopt;
  return span->second - span->first;
}

std::optional<Isometry3> narrowestTurn(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& object,
                                       const Isometry3& T_base_grasp, const PadPlacementConfig& cfg, double min_extent) {
  if (!(cfg.max_turn_deg > 0 && cfg.turn_step_deg > 0)) return std::nullopt;
  const Eigen::AlignedBox3d region = gripper.closingRegion();
  if (!region.sizes().allFinite()) return std::nullopt;
  // Turning about z moves no point's z or distance from the axis, so the
  // points that can enter the region at some turn are those within its
  // xy half-diagonal of the axis and within its z range: gathered once.
  const double reach2 = region.max().head<2>().cwiseMax(-region.min().head<2>()).squaredNorm();
  const Isometry3 T_grasp_base = T_base_grasp.inverse();
  std::vector<Eigen::Vector3d> near;
  for (const Eigen::Vector3d& p : object) {
    const Eigen::Vector3d q = T_grasp_base * p;
    if (q.z() >= region.min().z() && q.z() <= region.max().z() && q.head<2>().squaredNorm() <= reach2) near.push_back(q);
  }
  // closingExtent of what lies between the pads of the grasp turned by a (`near` is in the grasp frame).
  const auto extent = [&](double a) {
    return closingExtent(gripper, near, Isometry3(Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ())));
  };
  const std::optional<double> as_sampled = extent(0.0);
  if (!as_sampled) return std::nullopt;
  double best_angle = 0, best = *as_sampled;
  const int steps = static_cast<int>(std::floor(cfg.max_turn_deg / cfg.turn_step_deg + 1e-9));
  const double step = cfg.turn_step_deg * M_PI / 180.0;
  for (int k = 1; k <= steps; ++k) {
    for (const double a : {k * step, -k * step}) {
      const std::optional<double> e = extent(a);
      if (e && *e < best) std::tie(best, best_angle) = std::make_pair(*e, a);
    }
  }
  if (best_angle == 0 || *as_sampled - best < cfg.min_narrowing || best < min_extent) return std::nullopt;
  return T_base_grasp * Isometry3(Eigen::AngleAxisd(best_angle, Eigen::Vector3d::UnitZ()));
}

void PadPlacementConfig::validate() const {
  if (!(std::isfinite(max_shift) && max_shift >= 0))
    throw InputError("PadPlacementConfig.max_shift", "must be a finite length >= 0 m");
  if (!(max_turn_deg >= 0 && max_turn_deg <= 180))
    throw InputError("PadPlacementConfig.max_turn_deg", "must be an angle in [0, 180] degrees");
  if (!(std::isfinite(turn_step_deg) && turn_step_deg > 0))
    throw InputError("PadPlacementConfig.turn_step_deg", "must be a finite angle > 0 degrees");
  if (!(std::isfinite(min_narrowing) && min_narrowing >= 0))
    throw InputError("PadPlacementConfig.min_narrowing", "must be a finite length >= 0 m");
  if (!(seen_side_cos >= 0 && seen_side_cos <= 1))
    throw InputError("PadPlacementConfig.seen_side_cos", "must lie in [0, 1]");
  if (!(std::isfinite(seen_clearance) && seen_clearance >= 0))
    throw InputError("PadPlacementConfig.seen_clearance", "must be a finite length >= 0 m");
}

Placed placeBetweenPads(std::vector<Candidate>& candidates, const GripperModel& gripper, const CloudCollider& occupied,
                        const std::vector<Eigen::Vector3d>& seen, const Eigen::Vector3d& camera_centre,
                        const PadPlacementConfig& cfg, const std::function<bool(const Isometry3&)>& on_target) {
  Placed count;
  for (Candidate& c : candidates) {
    if (c.turn && !sceneCheck(occupied, *c.turn, gripper.pregraspDistance())) {
      c.T_base_grasp = *c.turn;
      ++count.turned;
    }
  }
  if (!(cfg.max_shift > 0)) return count;
  const double pad_face = gripper.widthMax() / 2;  // |y| of the open pads' faces
  // The grasp moved by `shift` along its y, if that is allowed, clear, and
  // still on the target when `stay` (it was there).
  auto moved = [&](const Candidate& c, double shift, bool stay) -> std::optional<Isometry3> {
    if (std::abs(shift) > cfg.max_shift || std::abs(shift) < 1e-4) return std::nullopt;
    Isometry3 T = c.T_base_grasp;
    T.translation() += c.T_base_grasp.linear().col(1) * shift;
    if (stay && !on_target(T)) return std::nullopt;
    if (occupied.collides(T, gripper.widthMax())) return std::nullopt;
    return T;
  };
  for (Candidate& c : candidates) {
    const bool stay = on_target && on_target(c.T_base_grasp);
    std::optional<Isometry3> placed;
    const Eigen::Vector3d to_camera = (camera_centre - c.T_base_grasp.translation()).normalized();
    const double facing = to_camera.dot(c.T_base_grasp.linear().col(1));
    if (cfg.seen_side_cos > 0 && std::abs(facing) >= cfg.seen_side_cos) {
      if (const auto span = closingSpan(gripper, seen, c.T_base_grasp)) {
        // The pad on the camera's side (+y when facing > 0) ends seen_clearance beyond the seen extreme there.
        const double side = facing > 0 ? 1.0 : -1.0;
        const double extreme = side > 0 ? span->second : span->first;
        placed = moved(c, extreme - side * (pad_face - cfg.seen_clearance), stay);
      }
    }
    if (!placed) {
      if (const auto span = closingSpan(gripper, occupied.points(), c.T_base_grasp))
        placed = moved(c, 0.5 * (span->first + span->second), stay);
    }
    if (!placed) continue;
    c.T_base_grasp = *placed;
    ++count.moved;
  }
  return count;
}

double closingWidth(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& points, const Isometry3& T_base_grasp) {
  const auto extent = closingExtent(gripper, points, T_base_grasp);
  return extent ? std::clamp(*extent, gripper.widthMin(), gripper.widthMax()) : gripper.widthMax();
}

namespace {

/// The boxes of the open pads, grasp frame.
std::vector<Eigen::AlignedBox3d> openPads(const GripperModel& gripper) {
  std::vector<Eigen::AlignedBox3d> pads;
  for (const GripperBox& b : gripper.boxes()) {
    if (b.name != "pad") continue;
    Eigen::AlignedBox3d box;
    for (const Eigen::Vector3d& c : gripper.boxCorners(b, gripper.widthMax())) box.extend(c);
    pads.push_back(box);
  }
  return pads;
}

}  // namespace

double padsHiddenDepth(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& surface,
                       const Eigen::Vector3d& camera_centre, const Isometry3& T_base_grasp, double ray_radius) {
  double deepest = 0.0;
  for (const Eigen::AlignedBox3d& box : openPads(gripper)) {
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d corner = T_base_grasp * box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
      deepest = std::max(deepest, hiddenDepth(surface, camera_centre, corner, ray_radius));
    }
    deepest = std::max(deepest, hiddenDepth(surface, camera_centre, T_base_grasp * box.center(), ray_radius));
  }
  return deepest;
}

bool squeezes(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& points, const Isometry3& T_base_grasp,
              double min_squeeze) {
  const auto extent = closingExtent(gripper, points, T_base_grasp);
  return extent && *extent >= gripper.widthMin() + min_squeeze;
}

bool closesWithin(const Isometry3& T_base_grasp, const Eigen::Vector3d& axis, double max_tilt_deg) {
  return max_tilt_deg > 0 && std::abs(T_base_grasp.linear().col(1).dot(axis)) >= std::cos(max_tilt_deg * M_PI / 180.0);
}

bool squeezesCreditingShadow(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& seen,
                             const std::vector<Eigen::Vector3d>& seen_and_shadow, const Eigen::Vector3d& up,
                             double max_tilt_deg, const Isometry3& T_base_grasp, double min_squeeze) {
  const bool credit = closesWithin(T_base_grasp, up, max_tilt_deg);
  return squeezes(gripper, credit ? seen_and_shadow : seen, T_base_grasp, min_squeeze);
}

}  // namespace unidiff
