#pragma once
// The scene as the camera saw it: scene.ply in the camera frame, metres.
#include <filesystem>

#include <opencv2/core.hpp>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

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

/// Number of points with finite coordinates.
std::size_t countValid(const Cloud& cloud);

}  // namespace unidiff
