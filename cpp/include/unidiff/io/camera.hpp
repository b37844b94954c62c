#pragma once
// A pinhole RGB-D camera and its pose in the robot base frame.
#include <filesystem>
#include <optional>

#include <Eigen/Core>

#include "unidiff/common/transform.hpp"
#include "unidiff/io/json_file.hpp"

namespace unidiff {

struct Camera {
  double fx = 0, fy = 0;  ///< focal lengths (pixels)
  double cx = 0, cy = 0;  ///< principal point (pixels)
  int width = 0, height = 0;  ///< image size (pixels)
  Isometry3 T_base_camera = Isometry3::Identity();  ///< optical frame (+z forward, +x right, +y down) in base

  /// Pixel (u = column, v = row) of a camera-frame point; nullopt behind the camera.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_camera) const;
};

/// Reads the `camera` object of a task or rig file; errors name `input`.
Camera cameraFromJson(const Json& j, const std::string& input);
Json cameraToJson(const Camera& c);

/// The mounted camera of the bundled scenes: modelsDir()/baxter/rig.json.
Camera loadRigCamera();

}  // namespace unidiff
