#include "unidiff/grounding/image_index.hpp"

#include <cmath>
#include <limits>

#include "unidiff/common/error.hpp"

namespace unidiff {

ImageIndex indexCloud(const Cloud& cloud, const Camera& camera, int mask_width, int mask_height,
                      const std::string& cloud_name, const std::string& mask_name) {
  ImageIndex idx;
  idx.width = mask_width;
  idx.height = mask_height;
  idx.depth = cv::Mat1f(mask_height, mask_width, std::numeric_limits<float>::quiet_NaN());
  idx.pixel_of_point.assign(cloud.size(), -1);
  const auto size_str = [](long long w, long long h) { return std::to_string(w) + "x" + std::to_string(h); };

  const std::size_t pixels = static_cast<std::size_t>(mask_width) * static_cast<std::size_t>(mask_height);
  const bool organized_flag = cloud.height > 1;
  if (organized_flag || cloud.size() == pixels) {
    // Organized: one vertex per pixel, row-major.
    if (organized_flag && (static_cast<int>(cloud.width) != mask_width || static_cast<int>(cloud.height) != mask_height)) {
      throw InputError(mask_name, "mask is " + size_str(mask_width, mask_height) + " but the organized cloud " + cloud_name +
                                      " is " + size_str(cloud.width, cloud.height));
    }
    idx.organized = true;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const auto& p = cloud.points[i];
      if (!std::isfinite(p.z)) continue;
      idx.pixel_of_point[i] = static_cast<int>(i);
      idx.depth(static_cast<int>(i / static_cast<std::size_t>(mask_width)), static_cast<int>(i % static_cast<std::size_t>(mask_width))) = p.z;
    }
    return idx;
  }

  // Unorganized: project with the intrinsics.
  if (camera.width != mask_width || camera.height != mask_height) {
    throw InputError(mask_name, "mask is " + size_str(mask_width, mask_height) + " but the camera image is " +
                                    size_str(camera.width, camera.height) + " (cloud " + cloud_name + " is unorganized, " +
                                    std::to_string(cloud.size()) + " points)");
  }
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    const auto& p = cloud.points[i];
    if (!std::isfinite(p.z)) continue;
    const auto uv = camera.project(Eigen::Vector3d(p.x, p.y, p.z));
    if (!uv) continue;
    const int u = static_cast<int>(std::lround((*uv)(0)));
    const int v = static_cast<int>(std::lround((*uv)(1)));
    if (u < 0 || v < 0 || u >= mask_width || v >= mask_height) continue;
    idx.pixel_of_point[i] = v * mask_width + u;
    float& d = idx.depth(v, u);
    if (!(d <= p.z)) d = p.z;  // nearest point wins (also replaces NaN)
  }
  return idx;
}

std::vector<int> pointsInMask(const ImageIndex& index, const Cloud& cloud, const cv::Mat1b& mask, double depth_tolerance) {
  std::vector<int> out;
  const auto* m = mask.ptr<unsigned char>(0);
  const auto* d = index.depth.ptr<float>(0);
  for (std::size_t i = 0; i < index.pixel_of_point.size(); ++i) {
    const int px = index.pixel_of_point[i];
    if (px < 0 || m[px] == 0) continue;
    if (!index.organized && cloud.points[i].z > d[px] + depth_tolerance) continue;  // occluded
    out.push_back(static_cast<int>(i));
  }
  return out;
}

}  // namespace unidiff
