#include "unidiff/io/overlay.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include <opencv2/imgproc.hpp>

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

void drawGripper(cv::Mat3b& image, const GripperModel& gripper, const Isometry3& T_base_grasp, double width,
                 const Camera& camera, const cv::Scalar& colour, int thickness) {
  const Isometry3 T_camera_grasp = camera.T_base_camera.inverse() * T_base_grasp;
  auto pixel = [&](const Eigen::Vector3d& p_grasp) -> std::optional<cv::Point> {
    const auto uv = camera.project(T_camera_grasp * p_grasp);
    if (!uv) return std::nullopt;
    return cv::Point(static_cast<int>(std::lround((*uv)(0))), static_cast<int>(std::lround((*uv)(1))));
  };
  static const int edges[12][2] = {{0, 1}, {1, 3}, {3, 2}, {2, 0}, {4, 5}, {5, 7}, {7, 6}, {6, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
  for (const GripperBox& b : gripper.boxes()) {
    if (b.name == "wrist") continue;
    const auto corners = gripper.boxCorners(b, width);
    std::optional<cv::Point> corner[8];
    for (std::size_t c = 0; c < 8; ++c) corner[c] = pixel(corners[c]);
    for (const auto& e : edges)
      if (corner[e[0]] && corner[e[1]]) cv::line(image, *corner[e[0]], *corner[e[1]], colour, thickness, cv::LINE_AA);
  }
  if (const auto c = pixel(gripper.graspCentre())) cv::circle(image, *c, 3 + thickness, colour, cv::FILLED, cv::LINE_AA);
}

void addInset(cv::Mat3b& image, const Cloud& points_base, const Camera& camera, double margin, int size) {
  const Isometry3 T_camera_base = camera.T_base_camera.inverse();
  double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
  for (const auto& p : points_base.points) {
    const auto uv = camera.project(T_camera_base * Eigen::Vector3d(p.x, p.y, p.z));
    if (!uv) continue;
    u0 = std::min(u0, (*uv)(0));
    u1 = std::max(u1, (*uv)(0));
    v0 = std::min(v0, (*uv)(1));
    v1 = std::max(v1, (*uv)(1));
  }
  if (!(u1 > u0 && v1 > v0)) return;
  const double side = std::max(u1 - u0, v1 - v0) * (1.0 + margin);
  const double cu = 0.5 * (u0 + u1), cv_ = 0.5 * (v0 + v1);
  cv::Rect roi(static_cast<int>(cu - side / 2), static_cast<int>(cv_ - side / 2), static_cast<int>(side), static_cast<int>(side));
  roi &= cv::Rect(0, 0, image.cols, image.rows);
  size = std::min({size, image.rows - 20, image.cols - 20});
  if (roi.width < 4 || roi.height < 4 || size < 16) return;
  cv::Mat3b zoom;
  const double scale = static_cast<double>(size) / std::max(roi.width, roi.height);
  if (scale <= 1.0) return;  // the object already fills the image
  cv::resize(image(roi), zoom, cv::Size(), scale, scale, cv::INTER_LINEAR);
  const cv::Rect dst(10, image.rows - 10 - zoom.rows, zoom.cols, zoom.rows);
  zoom.copyTo(image(dst));
  cv::rectangle(image, dst, cv::Scalar(255, 255, 255), 2);
  cv::rectangle(image, roi, cv::Scalar(255, 255, 255), 1);
}

}  // namespace unidiff
