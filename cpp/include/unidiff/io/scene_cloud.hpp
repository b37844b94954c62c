#pragma once
// The scene as the camera saw it, in the camera frame, metres: an organized
// or unorganized scene.ply, or a 16-bit depth PNG with the camera's intrinsics.
#include <filesystem>
#include <optional>

#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include "unidiff/io/camera.hpp"

namespace unidiff {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

struct SceneScan {
  Cloud cloud;        ///< camera frame, NaN where invalid
  cv::Mat3b colour;   ///< BGR image of an organized cloud with colours; empty otherwise
};

/// Reads a PLY (binary or ASCII, organized or not) with PCL. Invalid depth
/// (NaN or a zero point) becomes NaN. Throws InputError naming the file when
/// it is missing, not a PLY, truncated, has no x/y/z, or has no vertex.
/// An organized file keeps its width x height; an unorganized one has height 1.
SceneScan readSceneCloud(const std::filesystem::path& file);

/// A scene file and what reading it needs besides the file itself.
struct SceneSource {
  std::filesystem::path file;                   ///< scene.ply, or depth.png (chosen by the extension .png)
  std::optional<std::filesystem::path> colour;  ///< with a depth PNG: its registered colour image (for --render)
  double depth_unit_m = 0.001;                  ///< with a depth PNG: metres per count (RealSense default 1 mm)
};

/// Reads a 16-bit single-channel depth PNG (0 = no return) into an organized
/// cloud through the pinhole `camera` (x = z (u - cx) / fx, y = z (v - cy) / fy),
/// and the colour image if one is given. Throws InputError naming the file
/// when it is missing, not a PNG OpenCV reads, not 16-bit single-channel,
/// not the camera's size, or has no valid pixel; and naming the colour image
/// when it is missing, unreadable or of another size.
SceneScan readDepthImage(const std::filesystem::path& depth, double depth_unit_m, const Camera& camera,
                         const std::optional<std::filesystem::path>& colour = std::nullopt);

/// readDepthImage for a .png, readSceneCloud otherwise.
SceneScan readScene(const SceneSource& source, const Camera& camera);

/// Number of points with finite coordinates.
std::size_t countValid(const Cloud& cloud);

}  // namespace unidiff
