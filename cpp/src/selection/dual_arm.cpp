#include "unidiff/selection/dual_arm.hpp"

#include <algorithm>

#include "unidiff/collision/gripper_pair.hpp"

namespace unidiff {

namespace {

/// One arm's pruning: indices of at most cfg.pair_candidates reachable
/// grasps (lowest E(H,0,P) first) with their IK solutions.
struct Kept {
  std::vector<std::size_t> index;
  std::vector<ArmSolution> solution;
  ArmFunnel funnel;
};

Kept pruneArm(Arm arm, const std::vector<Candidate>& candidates, const CloudCollider& scene, const RobotModel& robot,
              double pregrasp_distance, const SelectionConfig& selection, const DualArmConfig& cfg,
              const ArmCollider* arm_links) {
  Kept kept;
  ArmFunnel& funnel = kept.funnel;
  funnel.fates.assign(candidates.size(), {Fate::AboveEnergy, {}});
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (candidates[i].energy < cfg.max_energy && candidates[i].energy_part < cfg.max_energy) order.push_back(i);
  funnel.energy_ok = static_cast<long>(order.size());
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return candidates[a].energy < candidates[b].energy; });
  KinematicsWorkspace ws(robot);
  for (std::size_t i : order) {
    CandidateFate& f = funnel.fates[i];
    if (const auto hit = sceneCheck(scene, candidates[i].T_base_grasp, pregrasp_distance)) {
      f.fate = *hit;
      continue;
    }
    ++funnel.collision_free;
    f.fate = Fate::NotTried;
    if (static_cast<int>(kept.index.size()) >= cfg.pair_candidates || funnel.ik_tried >= cfg.max_ik_candidates) continue;
    ++funnel.ik_tried;
    if (auto sol = reachWithArm(robot, ws, arm, candidates[i].T_base_grasp, pregrasp_distance, selection, arm_links,
                                &f.why)) {
      f = {Fate::Reachable, {}};
      kept.index.push_back(i);
      kept.solution.push_back(*sol);
    } else {
      f.fate = Fate::Unreachable;
    }
  }
  funnel.reachable = static_cast<long>(kept.index.size());
  return kept;
}

}  // namespace

namespace {

/// Every left x right pair, visited in `order`; the first collision-free one
/// that `accept` takes wins (accept may fill in its epsilon).
template <class Order, class Accept>
std::optional<PairChoice> firstPair(const std::vector<PairCandidate>& left, const std::vector<PairCandidate>& right,
                                    const GripperCollisionModel& model, double clearance, PairCounts* counts,
                                    const ArmPairCheck& arms, Order order, Accept accept) {
  PairCounts local;
  PairCounts& n = counts ? *counts : local;
  n = {};
  const GripperModel& gripper = model.gripper();
  std::vector<PairChoice> pairs;
  for (std::size_t a = 0; a < left.size(); ++a) {
    const Eigen::Vector3d ca = left[a].T_base_grasp * gripper.graspCentre();
    for (std::size_t b = 0; b < right.size(); ++b) {
      pairs.push_back({a, b, 0.0, (ca - right[b].T_base_grasp * gripper.graspCentre()).norm()});
    }
  }
  n.pairs = static_cast<long>(pairs.size());
  std::stable_sort(pairs.begin(), pairs.end(), order);
  PlacedGripper ga(model), gb(model);
  const double open = gripper.widthMax();
  for (PairChoice& p : pairs) {
    ++n.visited;
    ga.place(left[p.left].T_base_grasp, open);
    gb.place(right[p.right].T_base_grasp, open);
    if (grippersCollide(ga, gb, clearance)) continue;
    const auto& ma = left[p.left].motion;
    const auto& mb = right[p.right].motion;
    if (arms.links && ma && mb && armsMeet(*arms.links, *ma, *mb, arms.sample_step)) {
      ++n.arms_meet;
      continue;
    }
    ++n.collision_free;
    if (accept(p)) return p;
  }
  return std::nullopt;
}

/// Ferrari-Canny epsilon of both grippers' contacts together.
double pairEpsilon(const PairCandidate& a, const PairCandidate& b, const Eigen::Vector3d& centre,
                   double characteristic_length, const ForceClosureConfig& fc) {
  std::vector<Contact> four = a.contacts;
  four.insert(four.end(), b.contacts.begin(), b.contacts.end());
  return ferrariCannyEpsilon(four, centre, fc.friction, fc.cone_edges, characteristic_length);
}

}  // namespace

std::optional<PairChoice> lowestEnergyPair(const std::vector<PairCandidate>& left, const std::vector<PairCandidate>& right,
                                           const GripperCollisionModel& model, double clearance, PairCounts* counts,
                                           const ArmPairCheck& arms) {
  auto energy = [&](const PairChoice& p) { return left[p.left].energy + right[p.right].energy; };
  return firstPair(
      left, right, model, clearance, counts, arms, [&](const PairChoice& x, const PairChoice& y) { return energy(x) < energy(y); },
      [](PairChoice&) { return true; });
}

std::optional<PairChoice> widestStablePair(const std::vector<PairCandidate>& left, const std::vector<PairCandidate>& right,
                                           const GripperCollisionModel& model, double clearance,
                                           const Eigen::Vector3d& centre, double characteristic_length,
                                           const ForceClosureConfig& fc, PairCounts* counts,
                                           const ArmPairCheck& arms) {
  return firstPair(
      left, right, model, clearance, counts, arms,
      [&](const PairChoice& x, const PairChoice& y) {
        const bool ux = left[x.left].upright && right[x.right].upright;
        const bool uy = left[y.left].upright && right[y.right].upright;
        if (ux != uy) return ux;
        return x.distance > y.distance;
      },
      [&](PairChoice& p) {
        p.epsilon = pairEpsilon(left[p.left], right[p.right], centre, characteristic_length, fc);
        return p.epsilon > fc.min_epsilon;
      });
}

DualArmSelection selectDualArm(const std::vector<Candidate>& left, const std::vector<Candidate>& right,
                               const CloudCollider& scene, const SurfacePoints& object, double characteristic_length,
                               const RobotModel& robot, double pregrasp_distance, const SelectionConfig& selection,
                               const DualArmConfig& cfg, const StabilityConfig& stability, bool widest,
                               const ArmCollider* arm_links) {
  // IK dominates the per-arm pruning and the arms are independent: one thread each.
  Kept kept[2];
  const std::vector<Candidate>* side[2] = {&left, &right};
#pragma omp parallel for num_threads(2) schedule(static, 1)
  for (int a = 0; a < 2; ++a) {
    kept[a] = pruneArm(a == 0 ? Arm::Left : Arm::Right, *side[a], scene, robot, pregrasp_distance, selection, cfg,
                       arm_links);
  }
  DualArmSelection out;
  out.left = kept[0].funnel;
  out.right = kept[1].funnel;

  const GripperModel& gripper = scene.model().gripper();
  std::vector<PairCandidate> offered[2];
  for (int a = 0; a < 2; ++a) {
    for (std::size_t k = 0; k < kept[a].index.size(); ++k) {
      const Candidate& grasp = (*side[a])[kept[a].index[k]];
      PairCandidate c{grasp.T_base_grasp, grasp.energy, padContacts(gripper, object, grasp.T_base_grasp, stability),
                      std::nullopt};
      c.motion = executedMotion(robot, kept[a].solution[k]);
      c.upright = closesWithin(grasp.T_base_grasp, Eigen::Vector3d::UnitZ(), cfg.upright_tilt_deg);
      offered[a].push_back(std::move(c));
    }
  }
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < object.size(); ++i) centroid += object.point(i);
  if (object.size() > 0) centroid /= static_cast<double>(object.size());

  const double clearance = scene.config().dual_clearance;
  const ArmPairCheck arms{arm_links, selection.approach.sample_step};
  const auto choice = widest ? widestStablePair(offered[0], offered[1], scene.model(), clearance, centroid,
                                                characteristic_length, stability.force_closure, &out.pairs, arms)
                             : lowestEnergyPair(offered[0], offered[1], scene.model(), clearance, &out.pairs, arms);
  if (choice) {
    // The baseline's rule ignores force closure; its pair's epsilon is still measured, for comparison.
    const double epsilon = widest ? choice->epsilon
                                  : pairEpsilon(offered[0][choice->left], offered[1][choice->right], centroid,
                                                characteristic_length, stability.force_closure);
    out.pair = DualArmPair{kept[0].index[choice->left], kept[1].index[choice->right], kept[0].solution[choice->left],
                           kept[1].solution[choice->right], epsilon, choice->distance};
    out.left.fates[out.pair->left].fate = Fate::Chosen;
    out.right.fates[out.pair->right].fate = Fate::Chosen;
  }
  return out;
}

}  // namespace unidiff
