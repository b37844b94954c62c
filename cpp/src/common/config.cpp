#include "unidiff/config.hpp"

namespace unidiff {

void addConfigOptions(CLI::App& app, PlannerConfig& cfg) {
  GroundingConfig& g = cfg.grounding;
  const std::string group = "Grounding (masks + cloud -> P, Pt)";
  auto add = [&](const std::string& name, auto& value, const std::string& help) {
    app.add_option("--grounding." + name, value, help)->capture_default_str()->group(group);
  };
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
}

}  // namespace unidiff
