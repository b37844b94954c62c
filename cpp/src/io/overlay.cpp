#include "unidiff/io/overlay.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "unidiff/io/atomic_write.hpp"

namespace unidiff {

cv::Mat3b sceneImage(const SceneScan& scan, const Camera& camera) {
  if (!scan.colour.empty()) return scan.colour.clone();
  cv::Mat3b img(camera.height, camera.width, cv::Vec3b(40, 40, 40));
  const Cloud& c = scan.cloud;
  for (std::size_t i = 0; i < c.size(); ++i) {
    const auto& p = c.points[i];
    if (!std::isfinite(p.z)) continue;
    int u = 0, v = 0;
    if (c.height > 1) {
      u = static_cast<int>(i % c.width);
      v = static_cast<int>(i / c.width);
    } else {
      const auto uv = camera.project(Eigen::Vector3d(p.x, p.y, p.z));
      if (!uv) continue;
      u = static_cast<int>(std::lround((*uv)(0)));
      v = static_cast<int>(std::lround((*uv)(1)));
    }
    if (u < 0 || v < 0 || u >= img.cols || v >= img.rows) continue;
    const auto shade = static_cast<unsigned char>(std::clamp(255.0 - 120.0 * p.z, 30.0, 235.0));
    img(v, u) = cv::Vec3b(shade, shade, shade);
  }
  return img;
}

void drawPoints(cv::Mat3b& image, const Cloud& points_base, const Camera& camera, const cv::Scalar& colour, int radius) {
  const Isometry3 T_camera_base = camera.T_base_camera.inverse();
  for (const auto& p : points_base.points) {
    const auto uv = camera.project(T_camera_base * Eigen::Vector3d(p.x, p.y, p.z));
    if (!uv) continue;
    cv::circle(image, cv::Point(static_cast<int>(std::lround((*uv)(0))), static_cast<int>(std::lround((*uv)(1)))), radius,
               colour, cv::FILLED, cv::LINE_AA);
  }
}

void writeImageAtomic(const std::filesystem::path& file, const cv::Mat& image) {
  writeAtomically(file, [&](const std::filesystem::path& tmp) { return cv::imwrite(tmp.string(), image); });
}

}  // namespace unidiff
