#include "unidiff/io/overlay.hpp"

#include <cmath>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "unidiff/common/error.hpp"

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
  const std::string name = file.string();
  const std::filesystem::path dir = file.has_parent_path() ? file.parent_path() : std::filesystem::path(".");
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw InputError(name, "output folder does not exist");
  const std::filesystem::path tmp = dir / ("." + file.stem().string() + ".tmp" + std::to_string(::getpid()) + ".png");
  bool ok = false;
  try {
    ok = cv::imwrite(tmp.string(), image);
  } catch (const cv::Exception&) {
    ok = false;
  }
  if (!ok) {
    std::filesystem::remove(tmp, ec);
    throw InputError(name, "cannot write the image");
  }
  std::filesystem::rename(tmp, file, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw InputError(name, "cannot rename the temporary image into place");
  }
}

}  // namespace unidiff
