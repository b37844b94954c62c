#include "unidiff/app/planner.hpp"

#include <Eigen/Geometry>

#include "unidiff/collision/cloud_collider.hpp"
#include "unidiff/diffusion/langevin.hpp"
#include "unidiff/energy/energy_cloud.hpp"
#include "unidiff/selection/part_hit.hpp"
#include "unidiff/selection/single_arm.hpp"

namespace unidiff {

namespace {

GraspEnergy loadEnergy(const std::filesystem::path& weights, const std::string& gripper) {
  return GraspEnergy(loadEnergyWeights(weights.empty() ? defaultEnergyWeightsPath() : weights, gripper));
}

Isometry3 toBase(const GraspPose& H, const Normalisation& n) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::Quaterniond(H.R.cast<double>()).normalized().toRotationMatrix();
  T.translation() = n.toMetres(H.t);
  return T;
}

std::vector<Eigen::Vector3d> finitePoints(const Cloud& c) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(c.size());
  for (const auto& p : c.points)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out.emplace_back(p.x, p.y, p.z);
  return out;
}

/// The scene points inside the bounding box of every candidate's open
/// gripper (the boxes' corners, plus a margin): no other point can collide,
/// and the collider is built on far fewer points.
Cloud cropToGrippers(const Cloud& scene, const std::vector<Candidate>& candidates, const GripperModel& gripper) {
  Eigen::AlignedBox3d box;
  for (const Candidate& c : candidates) {
    for (const GripperBox& b : gripper.boxes())
      for (const Eigen::Vector3d& p : gripper.boxCorners(b, gripper.widthMax())) box.extend(c.T_base_grasp * p);
  }
  Cloud out;
  if (box.isEmpty()) return out;
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(0.01);
  const Eigen::AlignedBox3d grown(box.min() - margin, box.max() + margin);
  for (const auto& p : scene.points)
    if (grown.contains(Eigen::Vector3d(p.x, p.y, p.z))) out.push_back(p);
  return out;
}

}  // namespace

GraspPlanner::GraspPlanner(const std::filesystem::path& weights) : GraspPlanner(weights, GripperModel::loadDefault()) {}

GraspPlanner::GraspPlanner(const std::filesystem::path& weights, GripperModel gripper)
    : energy_(loadEnergy(weights, gripper.name())), robot_(RobotModel::loadDefault()), collision_model_(std::move(gripper)) {}

void GraspPlanner::plan(const GroundedScene& g, const Camera& camera, const PlannerConfig& cfg, std::uint64_t seed,
                        Result& r, StageTimer& timer, std::vector<SampledGrasp>* samples) const {
  if (r.mode == ArmMode::Dual) {
    r.status = ResultStatus::NoGrasp;
    r.reason = "dual-arm pair selection is not built yet: only single-arm tasks are planned";
    return;
  }
  const EnergyModelInfo& info = energy_.info();
  const Normalisation norm = Normalisation::fromObject(g.object, info.scale_m);
  const EnergyCloud P = EnergyCloud::prepare(g.object, norm, info);
  const EnergyCloud Pt = EnergyCloud::prepare(g.parts.front(), norm, info);
  timer.mark("prepare_clouds");

  const bool guided = cfg.method == GraspMethod::PartGuided;
  const LangevinSamples s = sampleLangevin(energy_, P, guided ? &Pt : nullptr, cfg.diffusion, seed);
  timer.mark("diffusion");

  std::vector<SampledGrasp> all(s.poses.size());
  std::vector<Candidate> candidates;
  long on_part = 0;
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    all[i].T_base_grasp = toBase(s.poses[i], norm);
    all[i].energy = s.energy_object[i];
    all[i].on_part = landsOnPart(energy_.centre(s.poses[i]), P.points(), Pt.points(), static_cast<float>(info.scale_m),
                                 cfg.part_hit);
    on_part += all[i].on_part;
    if (cfg.method == GraspMethod::Filter && !all[i].on_part) continue;
    candidates.push_back({all[i].T_base_grasp, all[i].energy, 0.0});
  }
  const CloudCollider scene(collision_model_, cropToGrippers(g.scene, candidates, gripper()), cfg.collision);
  timer.mark("scene_collider");
  const SingleArmSelection sel = selectSingleArm(candidates, scene, robot_, gripper().pregraspDistance(), cfg.selection);
  timer.mark("selection");

  r.candidates.emplace_back("samples", static_cast<long long>(s.poses.size()));
  r.candidates.emplace_back("on_part", on_part);
  if (cfg.method == GraspMethod::Filter) r.candidates.emplace_back("kept_on_part", static_cast<long long>(candidates.size()));
  r.candidates.emplace_back("collision_free", sel.collision_free);
  r.candidates.emplace_back("ik_tried", sel.ik_tried);
  r.candidates.emplace_back("chosen", sel.chosen ? 1 : 0);
  if (samples) *samples = std::move(all);
  if (!sel.chosen) {
    r.status = ResultStatus::NoGrasp;
    r.reason = candidates.empty()            ? "no sample landed on the part"
               : sel.collision_free == 0    ? "every candidate collides with the scene"
                                             : "no collision-free candidate is reachable by either arm";
    return;
  }
  const Candidate& c = candidates[*sel.chosen];
  GraspResult out;
  out.arm = armName(sel.solution->arm);
  out.T_base_grasp = c.T_base_grasp;
  out.T_camera_grasp = camera.T_base_camera.inverse() * c.T_base_grasp;
  out.width = closingWidth(gripper(), finitePoints(g.object), c.T_base_grasp);
  out.open_width = gripper().widthMax();
  out.energy = c.energy;
  const auto& names = robot_.jointNames(sel.solution->arm);
  for (int j = 0; j < kArmJoints; ++j) {
    out.joint_positions.emplace_back(names[static_cast<std::size_t>(j)], sel.solution->q_grasp[j]);
    out.pregrasp_joint_positions.emplace_back(names[static_cast<std::size_t>(j)], sel.solution->q_pregrasp[j]);
  }
  r.grasps.push_back(out);
  r.status = ResultStatus::Ok;
}

}  // namespace unidiff
