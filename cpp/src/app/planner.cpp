#include "unidiff/app/planner.hpp"

#include <algorithm>
#include <array>
#include <limits>
#include <optional>

#include <Eigen/Geometry>

#include "unidiff/collision/cloud_collider.hpp"
#include "unidiff/diffusion/langevin.hpp"
#include "unidiff/energy/energy_cloud.hpp"
#include "unidiff/grounding/cloud_filter.hpp"
#include "unidiff/selection/pad_contacts.hpp"
#include "unidiff/selection/part_hit.hpp"
#include "unidiff/selection/single_arm.hpp"
#include "unidiff/selection/surface_points.hpp"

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

/// The scene points that a candidate's open gripper may reach or hold: those
/// within 1 cm and `reach` (how far a candidate may still move) of the
/// bounding box of one of its boxes or of the closing region between its
/// pads (placeBetweenPads reads what lies there), as sampled and as turned
/// (Candidate::turn), swept `approach` back
/// along its -z (the checked approach), found through a grid of
/// 2 cm cells. No other point can collide, and the collider is built on far
/// fewer points: one bounding box over all the candidates held 144k of the
/// demo pot's 186k points (its wrists point every way), and building on them
/// took 0.1 s.
Cloud cropToGrippers(const Cloud& scene, const std::vector<Candidate>& candidates, const GripperModel& gripper,
                     double reach, double approach) {
  std::vector<std::array<Eigen::Vector3d, 8>> corners;  // grasp frame
  for (const GripperBox& b : gripper.boxes()) corners.push_back(gripper.boxCorners(b, gripper.widthMax()));
  if (const Eigen::AlignedBox3d region = gripper.closingRegion(); region.sizes().allFinite()) {
    auto& region_corners = corners.emplace_back();
    for (int k = 0; k < 8; ++k)
      region_corners[static_cast<std::size_t>(k)] = region.corner(static_cast<Eigen::AlignedBox3d::CornerType>(k));
  }
  const Eigen::Vector3d grow = Eigen::Vector3d::Constant(0.01 + reach);
  std::vector<Eigen::AlignedBox3d> boxes;
  Eigen::AlignedBox3d all;
  for (const Candidate& c : candidates) {
    for (const Isometry3* T : {&c.T_base_grasp, c.turn ? &*c.turn : nullptr}) {
      if (!T) continue;
      for (const auto& box_corners : corners) {
        Eigen::AlignedBox3d box;
        for (const Eigen::Vector3d& p : box_corners) {  // at the grasp and at the start of its approach
          box.extend(*T * p);
          box.extend(*T * Eigen::Vector3d(p - approach * Eigen::Vector3d::UnitZ()));
        }
        boxes.emplace_back(box.min() - grow, box.max() + grow);
        all.extend(boxes.back());
      }
    }
  }
  Cloud out;
  if (all.isEmpty()) return out;
  double cell = 0.02;
  while ((all.sizes() / cell).array().floor().prod() > double(1 << 22)) cell *= 2;
  const Eigen::Vector3i dims = ((all.sizes() / cell).array().floor().cast<int>() + 1).matrix();
  const auto cellOf = [&](const Eigen::Vector3d& p) -> Eigen::Vector3i {
    return ((p - all.min()) / cell).array().floor().cast<int>().min(dims.array() - 1).max(0);
  };
  const auto at = [&](int x, int y, int z) { return static_cast<std::size_t>((x * dims.y() + y) * dims.z() + z); };
  std::vector<char> marked(static_cast<std::size_t>(dims.prod()), 0);
  for (const Eigen::AlignedBox3d& b : boxes) {
    const Eigen::Vector3i lo = cellOf(b.min()), hi = cellOf(b.max());
    for (int x = lo.x(); x <= hi.x(); ++x) {
      for (int y = lo.y(); y <= hi.y(); ++y)
        std::fill_n(marked.begin() + static_cast<long>(at(x, y, lo.z())), hi.z() - lo.z() + 1, char(1));
    }
  }
  for (const auto& p : scene.points) {
    const Eigen::Vector3d x(p.x, p.y, p.z);
    if (!all.contains(x)) continue;  // NaN points too
    const Eigen::Vector3i c = cellOf(x);
    if (marked[at(c.x(), c.y(), c.z())]) out.push_back(p);
  }
  return out;
}

/// What the sampled grippers are kept off (CollisionGuard): the scene cloud
/// within a gripper's length of the object (distractors, the table) and the
/// camera's shadow behind the object. (Leaving the table's points to the
/// support barrier makes the demo pot 0.3 s faster, but Table 2's GSR fell
/// from 0.50 to 0.35 on the same scenes, with the one-sided placement at 60
/// degrees; CFR rose from 0.70 to 0.75.)
std::vector<Eigen::Vector3d> guardedPoints(const Cloud& scene, const std::vector<Eigen::Vector3d>& object,
                                           const Cloud& shadow) {
  Eigen::AlignedBox3d box;
  for (const auto& p : object) box.extend(p);
  std::vector<Eigen::Vector3d> out;
  if (box.isEmpty()) return out;
  const Eigen::Vector3d reach = Eigen::Vector3d::Constant(0.15);
  const Eigen::AlignedBox3d near(box.min() - reach, box.max() + reach);
  for (const auto& p : scene.points) {
    const Eigen::Vector3d x(p.x, p.y, p.z);
    if (x.allFinite() && near.contains(x)) out.push_back(x);
  }
  for (const auto& p : shadow.points) out.emplace_back(p.x, p.y, p.z);
  return out;
}

/// What the candidates' grippers are checked against (a CloudCollider on
/// it): the scene cloud plus the camera's shadow behind the object, cropped
/// to where the grippers are or may be centred to.
Cloud occupiedSpace(const GripperModel& gripper, const Cloud& scene, const Cloud& shadow,
                    const std::vector<Candidate>& candidates, const PlannerConfig& cfg) {
  Cloud occupied = scene;
  occupied += shadow;
  const double approach = cfg.collision.approach_step > 0 ? gripper.pregraspDistance() : 0.0;
  return cropToGrippers(occupied, candidates, gripper, cfg.selection.placement.max_shift, approach);
}

}  // namespace

GraspPlanner::GraspPlanner(const std::filesystem::path& weights) : GraspPlanner(weights, GripperModel::loadDefault()) {}

GraspPlanner::GraspPlanner(const std::filesystem::path& weights, GripperModel gripper)
    : energy_(loadEnergy(weights, gripper.name())), robot_(RobotModel::loadDefault()), collision_model_(std::move(gripper)) {}

namespace {

/// Mixes the run's seed into a distinct stream per target region.
std::uint64_t regionSeed(std::uint64_t seed, std::size_t region) { return seed + 0x9E3779B97F4A7C15ull * region; }
/// ... and per batch of samples (SelectionConfig::extra_rounds); batch 0 is the run's seed.
std::uint64_t roundSeed(std::uint64_t seed, int batch) { return seed + 0xD1B54A32D192ED03ull * std::uint64_t(batch); }

/// The object lies above the plane (its lowest observed point at most 2 cm
/// below it, for depth noise): the plane is what it stands on, not a wall.
bool standsOn(const std::vector<Eigen::Vector3d>& object, const Plane& plane) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& p : object) lowest = std::min(lowest, plane.signedDistance(p));
  return !object.empty() && lowest > -0.02;
}

/// The plane the support barrier keeps the grippers above: the table, when
/// the barrier is on and the object stands on it.
std::optional<Plane> supportPlane(const std::optional<Plane>& table, const std::vector<Eigen::Vector3d>& object,
                                  const PlannerConfig& cfg) {
  if (cfg.diffusion.support.enabled && table && standsOn(object, *table)) return table;
  return std::nullopt;
}

/// The object's observed surface (the pads' contacts, force closure): P's
/// points with normals from its dense points at StabilityConfig::normal_voxel.
SurfacePoints observedSurface(const GroundedScene& g, const Camera& camera, const StabilityConfig& cfg) {
  const std::vector<Eigen::Vector3d> dense = finitePoints(voxelDownsample(g.object_dense, cfg.normal_voxel));
  return estimateSurface(finitePoints(g.object), camera.T_base_camera.translation(), cfg.normal_radius, &dense);
}

double halfDiagonal(const std::vector<Eigen::Vector3d>& points) {
  Eigen::AlignedBox3d box;
  for (const auto& p : points) box.extend(p);
  return box.isEmpty() ? 1e-3 : std::max(0.5 * box.diagonal().norm(), 1e-3);
}

}  // namespace

GraspPlanner::Sampled GraspPlanner::sample(const EnergyCloud& P, const std::vector<Eigen::Vector3d>& object,
                                           const SqueezeTest& squeezed, const Cloud& target,
                                           const std::optional<Plane>& table, const Normalisation& norm,
                                           const PlannerConfig& cfg, std::uint64_t seed, bool on_target_only,
                                           const CollisionGuard* collision) const {
  const EnergyModelInfo& info = energy_.info();
  const EnergyCloud Pt = EnergyCloud::prepare(target, norm, info);
  const bool guided = cfg.method == GraspMethod::PartGuided;
  std::optional<SupportPlaneGuard> support;
  if (const auto plane = supportPlane(table, object, cfg)) {
    support.emplace(plane->normal, plane->offset, gripper(), norm, cfg.diffusion.support);
  }
  std::vector<const SamplingGuard*> guards = {collision};
  if (support) guards.push_back(&*support);
  const LangevinSamples s = sampleLangevin(energy_, P, guided ? &Pt : nullptr, cfg.diffusion, seed, guards);
  Sampled out;
  out.target = Pt;
  out.all.resize(s.poses.size());
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    SampledGrasp& a = out.all[i];
    a.T_base_grasp = toBase(s.poses[i], norm);
    a.energy = s.energy_object[i];
    a.on_part = landsOnPart(energy_.centre(s.poses[i]), P.points(), Pt.points(), static_cast<float>(info.scale_m),
                            cfg.part_hit);
    out.on_part += a.on_part;
    if (on_target_only && !a.on_part) {
      a.fate.fate = Fate::OffTarget;
      continue;
    }
    if (!squeezed(a.T_base_grasp)) {
      a.fate.fate = Fate::NothingToSqueeze;
      continue;
    }
    Candidate c{a.T_base_grasp, a.energy, guided ? s.energy_part[i] : 0.0};
    c.sample = i;
    c.turn = narrowestTurn(gripper(), object, c.T_base_grasp, cfg.selection.placement,
                           gripper().widthMin() + cfg.selection.min_squeeze);
    out.candidates.push_back(c);
  }
  return out;
}

void GraspPlanner::Sampled::noteFates(const std::vector<CandidateFate>& fates) {
  for (std::size_t i = 0; i < candidates.size() && i < fates.size(); ++i) all[candidates[i].sample].fate = fates[i];
}

void GraspPlanner::Sampled::append(Sampled&& more) {
  for (Candidate& c : more.candidates) c.sample += all.size();
  all.insert(all.end(), more.all.begin(), more.all.end());
  candidates.insert(candidates.end(), more.candidates.begin(), more.candidates.end());
  on_part += more.on_part;
  target = std::move(more.target);
}

std::optional<CollisionGuard> GraspPlanner::collisionGuard(const GroundedScene& g,
                                                         const std::vector<Eigen::Vector3d>& object,
                                                         const Cloud& shadow, const Normalisation& norm,
                                                         const PlannerConfig& cfg, bool dual) const {
  const CollisionGuardConfig& c = cfg.diffusion.collision;
  if (!(dual ? c.dual_arm : c.single_arm)) return std::nullopt;
  return CollisionGuard(guardedPoints(g.scene, object, shadow), gripper(), norm, cfg.diffusion.collision);
}

Placed GraspPlanner::place(Sampled& s, const EnergyCloud& P, const CloudCollider& occupied,
                           const std::vector<Eigen::Vector3d>& object, const Normalisation& norm, const Camera& camera,
                           const PlannerConfig& cfg) const {
  const float scale = static_cast<float>(energy_.info().scale_m);
  const auto on_target = [&](const Isometry3& T) {
    return landsOnPart(norm.toUnits(T * gripper().graspCentre()), P.points(), s.target.points(), scale, cfg.part_hit);
  };
  return placeBetweenPads(s.candidates, gripper(), occupied, object, camera.T_base_camera.translation(),
                          cfg.selection.placement, on_target);
}

GraspResult GraspPlanner::graspResult(const Candidate& c, const ArmSolution& sol, const Camera& camera,
                                      const std::vector<Eigen::Vector3d>& object, int part) const {
  GraspResult out;
  out.arm = armName(sol.arm);
  out.T_base_grasp = c.T_base_grasp;
  out.T_camera_grasp = camera.T_base_camera.inverse() * c.T_base_grasp;
  out.width = closingWidth(gripper(), object, c.T_base_grasp);
  out.open_width = gripper().widthMax();
  out.energy = c.energy;
  out.part = part;
  const auto& names = robot_.jointNames(sol.arm);
  for (int j = 0; j < kArmJoints; ++j) {
    out.joint_positions.emplace_back(names[static_cast<std::size_t>(j)], sol.q_grasp[j]);
    out.pregrasp_joint_positions.emplace_back(names[static_cast<std::size_t>(j)], sol.q_pregrasp[j]);
    out.via_joint_positions.emplace_back(names[static_cast<std::size_t>(j)], sol.q_via[j]);
  }
  return out;
}

void GraspPlanner::plan(const GroundedScene& g, const Camera& camera, const PlannerConfig& cfg, std::uint64_t seed,
                        Result& r, StageTimer& timer, std::vector<SampledGrasp>* samples) const {
  if (r.mode == ArmMode::Dual) {
    planDual(g, camera, cfg, seed, r, timer, samples);
    return;
  }
  const Normalisation norm = Normalisation::fromObject(g.object, energy_.info().scale_m);
  const EnergyCloud P = EnergyCloud::prepare(g.object, norm, energy_.info());
  const std::vector<Eigen::Vector3d> object = finitePoints(g.object);
  const bool on_part_only = cfg.method == GraspMethod::Filter ||
                            (cfg.method == GraspMethod::PartGuided && cfg.selection.on_part_only);
  const Cloud shadow = occlusionShadow(object, camera.T_base_camera.translation(), cfg.shadow);
  const std::optional<CollisionGuard> guard = collisionGuard(g, object, shadow, norm, cfg, false);
  timer.mark("shadow");
  const auto squeezed = [&](const Isometry3& T) { return squeezes(gripper(), object, T, cfg.selection.min_squeeze); };
  const bool guided = cfg.method == GraspMethod::PartGuided;
  // The risks selectSingleArm orders part-guided candidates by.
  const std::vector<Eigen::Vector3d> part = guided ? finitePoints(g.parts.front()) : std::vector<Eigen::Vector3d>{};
  const std::vector<Eigen::Vector3d> rest = guided ? offPartPoints(object, part, cfg.selection.off_part_gap)
                                                   : std::vector<Eigen::Vector3d>{};
  const std::vector<Eigen::Vector3d> dense =
      !guided ? std::vector<Eigen::Vector3d>{}
      : cfg.selection.patch_on_part ? onPartPoints(finitePoints(g.object_dense), part, cfg.selection.off_part_gap)
                                    : finitePoints(g.object_dense);
  const auto measureRisks = [&](std::vector<Candidate>& cs) {
    for (Candidate& c : cs) {
      c.off_part = nearestDistance(rest, c.T_base_grasp * gripper().graspCentre());
      c.pads_hidden = padsHiddenDepth(gripper(), object, camera.T_base_camera.translation(), c.T_base_grasp,
                                      cfg.selection.hidden_ray_radius);
      c.patch_area = largestPatchArea(gripper(), dense, c.T_base_grasp, cfg.stability.contacts.patch_tolerance);
    }
  };
  const ArmCollider arm_links(robot_, g.scene, cfg.selection.arm_links, &gripper());
  timer.mark("arm_collider");

  // A batch of samples, placed between their pads and measured, joins the
  // pool, and the selection is made over the pool; part-guided tasks draw
  // another batch while the choice is not wellPlaced (or there is none).
  const int max_batches = 1 + (guided ? std::max(0, cfg.selection.extra_rounds) : 0);
  Sampled s;
  Placed placed;
  std::optional<CloudCollider> scene;
  SingleArmSelection sel, first;  // over every batch drawn; over the first alone
  int batches = 0;
  while (batches < max_batches) {
    Sampled batch = sample(P, object, squeezed, g.parts.front(), g.table, norm, cfg, roundSeed(seed, batches),
                           on_part_only, guard ? &*guard : nullptr);
    ++batches;
    timer.mark("diffusion");
    std::vector<Candidate> pool = s.candidates;
    pool.insert(pool.end(), batch.candidates.begin(), batch.candidates.end());
    scene.emplace(collision_model_, occupiedSpace(gripper(), g.scene, shadow, pool, cfg), cfg.collision);
    timer.mark("scene_collider");
    const Placed p = place(batch, P, *scene, object, norm, camera, cfg);
    placed.turned += p.turned;
    placed.moved += p.moved;
    if (guided) measureRisks(batch.candidates);
    timer.mark("centring");
    s.append(std::move(batch));
    sel = selectSingleArm(s.candidates, *scene, robot_, gripper().pregraspDistance(), cfg.selection, &arm_links);
    timer.mark("selection");
    if (batches == 1) first = sel;
    if (sel.chosen && (!guided || wellPlaced(s.candidates[*sel.chosen], cfg.selection))) break;
  }
  if (batches > 1 && first.chosen && !(sel.chosen && wellPlaced(s.candidates[*sel.chosen], cfg.selection))) {
    // No batch gave a well-placed grasp: the first batch's choice stands. The
    // pool's would be another grasp of the same tier with a lower energy,
    // which within a tier does not predict a lift (taking it: Table 1's 210
    // scenes and 140 held out, 6 trials won and 4 lost; README).
    standFirstChoice(sel, first);
  }
  const std::vector<Candidate>& candidates = s.candidates;

  r.candidates.emplace_back("rounds", batches);
  r.candidates.emplace_back("samples", static_cast<long long>(s.all.size()));
  r.candidates.emplace_back("on_part", s.on_part);
  r.candidates.emplace_back(on_part_only ? "on_part_squeezed" : "squeezed",
                            static_cast<long long>(candidates.size()));
  r.candidates.emplace_back("turned", placed.turned);
  r.candidates.emplace_back("centred", placed.moved);
  r.candidates.emplace_back("collision_free", sel.collision_free);
  r.candidates.emplace_back("ik_tried", sel.ik_tried);
  r.candidates.emplace_back("chosen", sel.chosen ? 1 : 0);
  s.noteFates(sel.fates);
  if (samples) *samples = std::move(s.all);
  if (!sel.chosen) {
    r.status = ResultStatus::NoGrasp;
    r.reason = candidates.empty()            ? (on_part_only
                                                    ? "no sample on the part has something to squeeze between its pads"
                                                    : "no sample has something to squeeze between its pads")
               : sel.collision_free == 0    ? "every candidate collides with the scene"
                                             : "no collision-free candidate is reachable by either arm "
                                               "(IK, and its links clear of the scene on the way)";
    return;
  }
  const Candidate& chosen = candidates[*sel.chosen];
  r.grasps.push_back(graspResult(chosen, *sel.solution, camera, object, 0));
  if (cfg.method == GraspMethod::PartGuided) {  // what selectionOrder ranked it by (inf, unmeasured, is written null)
    r.selection = {{"rule", cfg.selection.min_patch_area > 0 ? "fewest_risks_then_pad_patch_then_energy"
                                                              : "fewest_risks_then_energy"},
                   {"off_part_m", chosen.off_part},
                   {"pads_hidden_m", chosen.pads_hidden},
                   {"patch_area_m2", chosen.patch_area},
                   {"well_placed", wellPlaced(chosen, cfg.selection)}};
  }
  r.status = ResultStatus::Ok;
}

void GraspPlanner::planDual(const GroundedScene& g, const Camera& camera, const PlannerConfig& cfg, std::uint64_t seed,
                            Result& r, StageTimer& timer, std::vector<SampledGrasp>* samples) const {
  if (!g.regions) throw std::logic_error("planDual: the grounded scene has no dual-arm regions");
  const Normalisation norm = Normalisation::fromObject(g.object, energy_.info().scale_m);
  const EnergyCloud P = EnergyCloud::prepare(g.object, norm, energy_.info());
  PlannerConfig per_arm = cfg;
  per_arm.diffusion.samples = cfg.dual.samples_per_arm;
  per_arm.method = GraspMethod::PartGuided;
  const bool baseline = cfg.method == GraspMethod::RandomRegions;
  const Regions regions = baseline ? randomFpsKnnRegions(g.object, cfg.dual.baseline_region_points, seed) : *g.regions;
  const std::vector<Eigen::Vector3d> object = finitePoints(g.object);
  ShadowConfig shadow_cfg = cfg.shadow;
  shadow_cfg.depth = cfg.shadow.depth_dual;
  const Cloud shadow = occlusionShadow(object, camera.T_base_camera.translation(), shadow_cfg);
  const std::optional<CollisionGuard> guard = collisionGuard(g, object, shadow, norm, cfg, true);
  timer.mark("shadow");
  const CollisionGuard* guard_ptr = guard ? &*guard : nullptr;
  std::vector<Eigen::Vector3d> with_shadow = object;
  const std::vector<Eigen::Vector3d> shadow_points = finitePoints(shadow);
  with_shadow.insert(with_shadow.end(), shadow_points.begin(), shadow_points.end());
  // Without a table the object stands on, there is no up to credit the shadow along.
  const bool on_table = g.table && standsOn(object, *g.table);
  const Eigen::Vector3d up = on_table ? g.table->normal : Eigen::Vector3d::UnitZ();
  const double tilt = on_table ? cfg.dual.squeeze_shadow_tilt_deg : 0.0;
  const auto squeezed = [&](const Isometry3& T) {
    return squeezesCreditingShadow(gripper(), object, with_shadow, up, tilt, T, cfg.selection.min_squeeze);
  };
  Sampled left = sample(P, object, squeezed, regions.left, g.table, norm, per_arm, regionSeed(seed, 0),
                        cfg.dual.on_region_only, guard_ptr);
  Sampled right = sample(P, object, squeezed, regions.right, g.table, norm, per_arm, regionSeed(seed, 1),
                         cfg.dual.on_region_only, guard_ptr);
  timer.mark("diffusion");

  std::vector<Candidate> both = left.candidates;
  both.insert(both.end(), right.candidates.begin(), right.candidates.end());
  const CloudCollider scene(collision_model_, occupiedSpace(gripper(), g.scene, shadow, both, cfg), cfg.collision);
  timer.mark("scene_collider");
  const Placed placed[] = {place(left, P, scene, object, norm, camera, cfg), place(right, P, scene, object, norm, camera, cfg)};
  timer.mark("centring");
  const ArmCollider arm_links(robot_, g.scene, cfg.selection.arm_links, &gripper());
  timer.mark("arm_collider");
  const SurfacePoints surface = observedSurface(g, camera, cfg.stability);
  timer.mark("surface_normals");
  const DualArmSelection sel = selectDualArm(left.candidates, right.candidates, scene, surface, halfDiagonal(object),
                                             robot_, gripper().pregraspDistance(), cfg.selection, cfg.dual,
                                             cfg.stability, !baseline, &arm_links);
  timer.mark("selection");

  const std::pair<const char*, const Sampled*> arms[] = {{"left", &left}, {"right", &right}};
  const std::pair<const char*, const ArmFunnel*> funnels[] = {{"left", &sel.left}, {"right", &sel.right}};
  for (std::size_t a = 0; a < 2; ++a) {
    const std::string side = arms[a].first;
    r.candidates.emplace_back(side + ".samples", static_cast<long long>(arms[a].second->all.size()));
    r.candidates.emplace_back(side + ".on_part", arms[a].second->on_part);
    r.candidates.emplace_back(side + ".squeezed", static_cast<long long>(arms[a].second->candidates.size()));
    r.candidates.emplace_back(side + ".energy_ok", funnels[a].second->energy_ok);
    r.candidates.emplace_back(side + ".collision_free", funnels[a].second->collision_free);
    r.candidates.emplace_back(side + ".ik_tried", funnels[a].second->ik_tried);
    r.candidates.emplace_back(side + ".reachable", funnels[a].second->reachable);
  }
  r.candidates.emplace_back("turned", placed[0].turned + placed[1].turned);
  r.candidates.emplace_back("centred", placed[0].moved + placed[1].moved);
  r.candidates.emplace_back("pairs", sel.pairs.pairs);
  r.candidates.emplace_back("pairs_visited", sel.pairs.visited);
  r.candidates.emplace_back("pairs_arms_meet", sel.pairs.arms_meet);
  r.candidates.emplace_back("pairs_collision_free", sel.pairs.collision_free);
  r.candidates.emplace_back("chosen", sel.pair ? 1 : 0);
  left.noteFates(sel.left.fates);
  right.noteFates(sel.right.fates);
  for (SampledGrasp& a : right.all) a.region = 1;
  if (samples) {
    *samples = std::move(left.all);
    samples->insert(samples->end(), right.all.begin(), right.all.end());
  }
  if (!sel.pair) {
    r.status = ResultStatus::NoGrasp;
    const ArmFunnel* empty = sel.left.reachable == 0 ? &sel.left : sel.right.reachable == 0 ? &sel.right : nullptr;
    if (empty) {
      const std::string side = empty == &sel.left ? "left" : "right";
      r.reason = arms[empty == &sel.left ? 0 : 1].second->candidates.empty()
                     ? "no " + side + "-region sample has something to squeeze between its pads"
                 : empty->energy_ok == 0 ? "no " + side + "-region sample is below the energy threshold"
                 : empty->collision_free == 0 ? "every " + side + "-region candidate collides with the scene"
                                              : "no " + side + "-region candidate is reachable by the " + side + " arm";
    } else {
      r.reason = sel.pairs.collision_free == 0 ? (sel.pairs.arms_meet > 0 ? "every candidate pair of grippers or arms collides"
                                                                          : "every candidate pair of grippers collides")
                                               : "no collision-free pair holds the object in force closure";
    }
    return;
  }
  const DualArmPair& p = *sel.pair;
  r.grasps.push_back(graspResult(left.candidates[p.left], p.left_solution, camera, object, 0));
  r.grasps.push_back(graspResult(right.candidates[p.right], p.right_solution, camera, object, 1));
  r.selection = {{"rule", baseline ? "lowest_energy" : "widest_in_force_closure"},
                 {"regions", toString(regions.split)},
                 {"pair_epsilon", p.epsilon},
                 {"pair_distance_m", p.distance},
                 {"friction", cfg.stability.force_closure.friction}};
  r.status = ResultStatus::Ok;
}

}  // namespace unidiff
