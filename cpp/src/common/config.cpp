#include "unidiff/config.hpp"

#include "unidiff/common/error.hpp"

namespace unidiff {

const char* toString(GraspMethod m) {
  switch (m) {
    case GraspMethod::Object: return "object";
    case GraspMethod::Filter: return "filter";
    case GraspMethod::PartGuided: return "part-guided";
    case GraspMethod::RandomRegions: return "random-regions";
  }
  return "?";
}

GraspMethod parseGraspMethod(const std::string& text) {
  for (GraspMethod m : {GraspMethod::Object, GraspMethod::Filter, GraspMethod::PartGuided, GraspMethod::RandomRegions})
    if (text == toString(m)) return m;
  throw InputError("--method", "'" + text + "' is not one of object, filter, part-guided, random-regions");
}

void addConfigOptions(CLI::App& app, PlannerConfig& cfg) {
  auto adder = [&app](const std::string& stage, const std::string& group) {
    return [&app, stage, group](const std::string& name, auto& value, const std::string& help) {
      app.add_option("--" + stage + "." + name, value, help)->capture_default_str()->group(group);
    };
  };
  GroundingConfig& g = cfg.grounding;
  auto add = adder("grounding", "Grounding (masks + cloud -> P, Pt)");
  add("edge-depth-jump", g.edge_depth_jump, "m; mask pixels spanning more depth than this in 3x3 are dropped (flying pixels)");
  add("min-component-pixels", g.min_component_pixels, "pixels; smaller mask components are dropped");
  add("min-component-fraction", g.min_component_fraction, "mask components below this fraction of the largest are dropped");
  add("object-mask-dilation", g.object_mask_dilation, "pixels; part pixels must lie within the object mask dilated by this");
  add("outlier-neighbours", g.outlier_neighbours, "statistical outlier removal: neighbours per point");
  add("outlier-std-ratio", g.outlier_std_ratio, "statistical outlier removal: std-dev multiplier");
  add("object-points", g.object_points, "target size of P after voxel down-sampling");
  add("part-points", g.part_points, "target size of each Pt after voxel down-sampling");
  add("scene-voxel", g.scene_voxel, "m; voxel of the scene cloud (collision, table plane, clustering)");
  add("min-points", g.min_points, "fewer points than this in P or Pt is an input error");
  add("plane-distance", g.plane_distance, "m; RANSAC inlier distance of the table plane");
  add("plane-iterations", g.plane_iterations, "RANSAC iterations of the table plane");
  add("plane-max-tilt-deg", g.plane_max_tilt_deg, "deg; the table normal is within this of base +z");
  add("cluster-tolerance", g.cluster_tolerance, "m; Euclidean clustering distance (object recovery)");

  LangevinConfig& d = cfg.diffusion;
  auto addd = adder("diffusion", "Diffusion (annealed Langevin on SE(3))");
  addd("samples", d.samples, "N, poses sampled together (also --samples)");
  addd("annealed-steps", d.annealed_steps, "T, steps with the noise level falling from k = 1 to 0");
  addd("refine-steps", d.refine_steps, "noise-free steps at k = 0 after annealing");
  addd("k-start", d.k_start, "noise level of the first annealed step (1 = object size, any rotation)");
  addd("step", d.step, "step size c = step * sigma(k)^2 (annealed phase)");
  addd("refine-step", d.refine_step, "step size c = refine-step * sigma(0)^2 (refinement)");
  addd("noise", d.noise, "scale of the injected noise");
  addd("part-far-radius", d.part_far_radius, "far-field radius on the part cloud (units of 0.1 m; 0 = the model's)");
  addd("init-spread", d.init_spread, "std of the initial grasp-centre offset from a target point (units of 0.1 m)");
  addd("max-translation", d.max_translation, "clip of one translation step (units of 0.1 m)");
  addd("max-rotation", d.max_rotation, "clip of one rotation step (rad)");
  addd("support", d.support.enabled, "keep the grippers above the table plane while sampling (a barrier on the energy)");
  addd("support-margin", d.support.margin_m, "m; gripper points are pushed up until this far above the table plane");
  addd("support-weight", d.support.weight, "stiffness of the table barrier (per (0.1 m)^2)");
  addd("support-implicit", d.support.implicit,
       "step the table barrier implicitly (stable at any stiffness; with the 40 mm energy: weight 10000, margin 0.006)");
  addd("collision-single", d.collision.single_arm,
       "single-arm tasks: keep the open grippers off the scene points and the shadow while sampling (a barrier; 0/1)");
  addd("collision-dual", d.collision.dual_arm, "dual-arm tasks: the same barrier (0/1)");
  addd("collision-margin", d.collision.margin_m, "m; the gripper boxes are grown by this in that barrier");
  addd("collision-weight", d.collision.weight, "stiffness of the collision barrier (per (0.1 m)^2)");
  addd("collision-k", d.collision.k_max, "the collision barrier acts from this noise level down (1 = always)");

  auto addc = adder("collision", "Collision (gripper against the scene cloud)");
  addc("point-radius", cfg.collision.point_radius, "m; each scene point is a sphere of this radius");
  addc("allowed-points", cfg.collision.allowed_points, "scene points inside the gripper still counted as free (sensor noise)");
  addc("approach-step", cfg.collision.approach_step,
       "m; candidates are checked at this spacing along their approach from the pre-grasp (0 = at the grasp only)");
  addc("dual-clearance", cfg.collision.dual_clearance, "m; the two grippers of a pair closer than this collide");
  addc("shadow-depth", cfg.shadow.depth, "m; the camera's shadow this far behind P counts as occupied (0 = off)");
  addc("shadow-depth-dual", cfg.shadow.depth_dual, "m; the same for dual-arm tasks (thicker parts: slabs, rims)");
  addc("shadow-step", cfg.shadow.step, "m; spacing of the shadow points along each ray");

  auto adds = adder("selection", "Selection (reachability, part hit)");
  adds("max-ik-candidates", cfg.selection.max_ik_candidates, "IK is tried on at most this many collision-free grasps");
  adds("max-centring", cfg.selection.placement.max_shift,
       "m; grasps are placed between their pads (centred, or one-sided) when that moves them at most this (0 = off)");
  adds("seen-side-cos", cfg.selection.placement.seen_side_cos,
       "a closing axis this aligned (cos) with the camera ray has a seen and an unseen pad (0 = always centre)");
  adds("seen-clearance", cfg.selection.placement.seen_clearance,
       "m; there, the seen-side pad is put this far from the seen surface, the rest of the opening left to the unseen side");
  adds("max-turn", cfg.selection.placement.max_turn_deg,
       "degrees; before that, grasps turn about their approach axis by at most this to where what lies between "
       "their pads is narrowest (0 = off)");
  adds("turn-step", cfg.selection.placement.turn_step_deg, "degrees; the turns tried are the multiples of this");
  adds("min-narrowing", cfg.selection.placement.min_narrowing,
       "m; a grasp turns only when that narrows what lies between its pads by at least this");
  adds("on-part-only", cfg.selection.on_part_only,
       "part-guided single-arm: keep only grasps whose centre lands on Pt (0/1)");
  adds("part-clearance", cfg.selection.part_clearance,
       "m; part-guided single-arm: grasps centred within this of the rest of the object run a risk and are tried later");
  adds("max-hidden-depth", cfg.selection.max_hidden_depth,
       "m; so do grasps whose open pads lie more than this behind the object's visible surface "
       "(as deep as the shadow: beyond it the scene check has nothing to test against)");
  adds("min-patch-area", cfg.selection.min_patch_area,
       "m^2; single arm: among grasps of as many risks, those whose larger pad patch on the object is this large go first (0 = off)");
  adds("extra-rounds", cfg.selection.extra_rounds,
       "part-guided single arm: when the chosen grasp runs a risk or pads a small patch, sample up to this many "
       "more batches and choose again over all (0 = one batch)");
  adds("patch-on-part", cfg.selection.patch_on_part,
       "measure that patch on the part's points only, not on the rest of the object (0/1)");
  adds("min-squeeze", cfg.selection.min_squeeze, "m; what lies between the pads must be this much wider than their closed gap");
  adds("ik-restarts", cfg.selection.ik.max_restarts, "random IK restarts per solve (of the grasp; the pre-grasp starts from it)");
  adds("max-approach-joint-move", cfg.selection.max_approach_joint_move,
       "rad; no joint may move more than this from the pre-grasp to the grasp (same IK branch)");
  adds("arm-links", cfg.selection.arm_links.enabled, "check the arm's links against the scene along its path (0/1)");
  adds("arm-link-margin", cfg.selection.arm_links.margin, "m added to the URDF link radii in that check");
  adds("via-height", cfg.selection.approach.via_height, "m; the arm passes this far above the pre-grasp (0 = no via pose)");
  adds("part-reach", cfg.part_hit.reach, "m; a grasp is on Pt when its centre is this close to a Pt point");
  adds("part-slack", cfg.part_hit.slack, "m; and at most this much farther from Pt than from P");

  DualArmConfig& u = cfg.dual;
  auto addu = adder("dual", "Dual-arm pair selection");
  addu("samples-per-arm", u.samples_per_arm, "N, diffusion samples per target region (dual-arm tasks)");
  addu("on-region-only", u.on_region_only, "keep only grasps whose centre lands on their region (0/1)");
  addu("squeeze-shadow-tilt", u.squeeze_shadow_tilt_deg,
       "deg; grasps closing within this of the table's normal also count the camera's shadow as something to "
       "squeeze (0 = what was seen only)");
  addu("upright-tilt", u.upright_tilt_deg,
       "deg; pairs whose two grippers close within this of vertical are visited first, widest first (0 = widest "
       "first only)");
  addu("max-energy", u.max_energy, "delta: a grasp is kept when E(H,0,P) and E(H,0,Pt_i) are both below it");
  addu("pair-candidates", u.pair_candidates, "reachable grasps kept per arm before pairing");
  addu("max-ik-candidates", u.max_ik_candidates, "IK is tried on at most this many grasps per arm");
  addu("baseline-region-points", u.baseline_region_points, "points per region of --method random-regions (FPS centre + KNN)");

  StabilityConfig& q = cfg.stability;
  auto addq = adder("stability", "Stability (force closure on the observed surface)");
  addq("normal-radius", q.normal_radius, "m; neighbourhood of the surface normals of P (contacts)");
  addq("normal-voxel", q.normal_voxel, "m; the observed object points are down-sampled to this voxel for those normals");
  addq("friction", q.force_closure.friction, "friction coefficient at the pads");
  addq("min-epsilon", q.force_closure.min_epsilon,
       "a pair is in force closure when the Ferrari-Canny epsilon of its four pads exceeds this");
}

}  // namespace unidiff
