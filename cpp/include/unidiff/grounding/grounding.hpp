#pragma once
// The grounding stage: scene cloud + masks -> the object cloud P, the part
// cloud(s) Pt and the scene points, all in the robot base frame.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "unidiff/common/stage_timer.hpp"
#include "unidiff/grounding/grounding_config.hpp"
#include "unidiff/grounding/object_recovery.hpp"
#include "unidiff/grounding/regions.hpp"
#include "unidiff/io/camera.hpp"
#include "unidiff/io/scene_cloud.hpp"
#include "unidiff/io/task.hpp"

namespace unidiff {

struct NamedMask {
  cv::Mat1b mask;
  std::string name;  ///< the file it came from, for errors
};

struct GroundingInputs {
  const Cloud* scene_camera = nullptr;  ///< scene.ply, camera frame
  std::string scene_name;
  Camera camera;                        ///< T_base_camera; intrinsics for an unorganized cloud
  std::optional<NamedMask> object_mask;
  std::vector<NamedMask> part_masks;    ///< one or two
  ArmMode mode = ArmMode::Single;
};

struct GroundedScene {
  Cloud object;               ///< P: cleaned, down-sampled (base frame)
  /// P before its down-sampling: every observed point of the object, outliers
  /// removed (base frame), where selection needs the surface at the camera's
  /// resolution (the pads' contact patches: largestPatchArea).
  Cloud object_dense;
  std::vector<Cloud> parts;   ///< Pt, or Pt1 Pt2 when two named regions are given (base frame)
  Cloud scene;                ///< every valid point, voxel-filtered, table included (base frame)
  std::optional<Regions> regions;  ///< dual-arm target regions
  bool object_from_mask = false;   ///< false: recovered by plane removal + clustering
  std::optional<Plane> table;      ///< the table plane of the scene cloud (RANSAC, base frame); none found: nullopt
  std::map<std::string, long long> counts;  ///< pixels and points after each step
  StageTimer timing;
};

/// Runs the grounding stage. Bad inputs (mask of another size, empty mask, a
/// mask over invalid depth only, too few points) throw InputError naming the input.
GroundedScene ground(const GroundingInputs& in, const GroundingConfig& cfg);

}  // namespace unidiff
