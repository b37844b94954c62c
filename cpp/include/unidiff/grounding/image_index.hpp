#pragma once
// The link between the scene cloud and image pixels, so that masks select points.
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "unidiff/io/camera.hpp"
#include "unidiff/io/scene_cloud.hpp"

namespace unidiff {

struct ImageIndex {
  int width = 0, height = 0;
  /// Pixel (row-major index v * width + u) of each cloud point; -1 when invalid or outside the image.
  std::vector<int> pixel_of_point;
  /// Camera-frame depth (m) per pixel, NaN where nothing was seen (nearest point for an unorganized cloud).
  cv::Mat1f depth;
  bool organized = false;
};

/// Indexes `cloud` (camera frame) for masks of `mask_width` x `mask_height`.
/// Organized: one vertex per pixel, row-major, and the size must match the
/// masks. Unorganized: points are projected with `camera`'s intrinsics, whose
/// image size must match the masks. Throws InputError naming `mask_name` or
/// `cloud_name` on a size mismatch.
ImageIndex indexCloud(const Cloud& cloud, const Camera& camera, int mask_width, int mask_height,
                      const std::string& cloud_name, const std::string& mask_name);

/// Indices of the points whose pixel is inside `mask` and which are visible
/// there (within `depth_tolerance` m of the pixel's nearest depth).
std::vector<int> pointsInMask(const ImageIndex& index, const Cloud& cloud, const cv::Mat1b& mask,
                              double depth_tolerance = 0.01);

}  // namespace unidiff
