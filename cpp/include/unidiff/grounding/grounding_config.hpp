#pragma once
// Tunables of the grounding stage (masks + scene cloud -> P, Pt, scene points).
#include <cstdint>

namespace unidiff {

struct GroundingConfig {
  // --- mask clean-up (OpenCV) ---
  double edge_depth_jump = 0.02;      ///< m; a mask pixel whose 3x3 neighbourhood spans more depth than this is a depth-edge (flying) pixel and is dropped
  int min_component_pixels = 30;      ///< pixels; smaller connected components of a mask are noise
  double min_component_fraction = 0.15;  ///< components smaller than this fraction of the largest are dropped
  int object_mask_dilation = 5;       ///< pixels; part pixels must lie within the object mask dilated by this

  // --- point clean-up (PCL) ---
  int outlier_neighbours = 16;        ///< statistical outlier removal: neighbours per point
  double outlier_std_ratio = 2.0;     ///< statistical outlier removal: std-dev multiplier
  int object_points = 2048;           ///< target size of P after voxel down-sampling
  int part_points = 1024;             ///< target size of each Pt after voxel down-sampling
  double scene_voxel = 0.004;         ///< m; voxel of the scene cloud (collision, table plane, clustering)
  int min_points = 20;                ///< fewer valid points than this in P or Pt is an input error

  // --- object recovery without an object mask ---
  double plane_distance = 0.01;       ///< m; RANSAC inlier distance of the table plane
  int plane_iterations = 500;         ///< RANSAC iterations
  double plane_max_tilt_deg = 25.0;   ///< the table normal is within this of base +z
  double cluster_tolerance = 0.012;   ///< m; Euclidean clustering distance

  std::uint64_t seed = 0;             ///< RANSAC seed
};

}  // namespace unidiff
