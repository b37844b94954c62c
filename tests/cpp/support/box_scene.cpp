#include "support/box_scene.hpp"

#include <cmath>
#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <pcl/io/ply_io.h>

namespace unidiff::test {

namespace {

/// Ray-box slab test: distance along the unit ray, or +inf.
double hitBox(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const AxisBox& b) {
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (b.lo[a] - o[a]) / d[a], tb = (b.hi[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return std::numeric_limits<double>::infinity();
  }
  return t0;
}

}  // namespace

BoxScene makeBoxScene(bool two_handles, double scale) {
  BoxScene s;
  s.camera = loadRigCamera();
  s.camera.fx *= scale;
  s.camera.fy *= scale;
  s.camera.cx *= scale;
  s.camera.cy *= scale;
  s.camera.width = static_cast<int>(std::lround(s.camera.width * scale));
  s.camera.height = static_cast<int>(std::lround(s.camera.height * scale));
  const double z0 = s.table_z;
  s.boxes.push_back({{0.66, -0.04, z0}, {0.74, 0.04, z0 + 0.10}, 1});
  s.boxes.push_back({{0.69, 0.04, z0 + 0.03}, {0.71, 0.075, z0 + 0.08}, 2});
  if (two_handles) s.boxes.push_back({{0.69, -0.075, z0 + 0.03}, {0.71, -0.04, z0 + 0.08}, 4});
  s.boxes.push_back({{0.60, -0.25, z0}, {0.66, -0.17, z0 + 0.06}, 3});
  rayCast(s);
  return s;
}

void rayCast(BoxScene& s) {
  const Camera& c = s.camera;
  s.cloud = Cloud(static_cast<std::uint32_t>(c.width), static_cast<std::uint32_t>(c.height));
  s.cloud.is_dense = false;
  s.labels = cv::Mat1b(c.height, c.width, static_cast<unsigned char>(0));
  const Eigen::Vector3d o = c.T_base_camera.translation();
  const Isometry3 T_camera_base = c.T_base_camera.inverse();
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < c.height; ++v) {
    for (int u = 0; u < c.width; ++u) {
      const Eigen::Vector3d ray_cam((u - c.cx) / c.fx, (v - c.cy) / c.fy, 1.0);
      const Eigen::Vector3d d = (c.T_base_camera.linear() * ray_cam).normalized();
      double best = std::numeric_limits<double>::infinity();
      int label = 0;
      for (const AxisBox& b : s.boxes) {
        const double t = hitBox(o, d, b);
        if (t < best) {
          best = t;
          label = b.label;
        }
      }
      // The table: z = table_z, within 0.3..1.1 m in x and |y| < 0.6.
      if (d.z() < 0) {
        const double t = (s.table_z - o.z()) / d.z();
        const Eigen::Vector3d p = o + t * d;
        if (t < best && p.x() > 0.3 && p.x() < 1.1 && std::abs(p.y()) < 0.6) {
          best = t;
          label = 0;
        }
      }
      auto& pt = s.cloud(static_cast<std::size_t>(u), static_cast<std::size_t>(v));
      if (std::isfinite(best)) {
        const Eigen::Vector3d pc = T_camera_base * (o + best * d);
        pt.x = static_cast<float>(pc.x());
        pt.y = static_cast<float>(pc.y());
        pt.z = static_cast<float>(pc.z());
        s.labels(v, u) = static_cast<unsigned char>(label);
      } else {
        pt.x = pt.y = pt.z = nan;
      }
    }
  }
}

cv::Mat1b labelMask(const BoxScene& s, const std::vector<int>& labels) {
  cv::Mat1b m(s.labels.size(), static_cast<unsigned char>(0));
  for (int v = 0; v < m.rows; ++v) {
    for (int u = 0; u < m.cols; ++u) {
      for (int l : labels) {
        if (s.labels(v, u) == l) m(v, u) = 255;
      }
    }
  }
  return m;
}

void writeBoxScene(const BoxScene& s, const std::filesystem::path& dir) {
  pcl::io::savePLYFileBinary((dir / "scene.ply").string(), s.cloud);
  cv::imwrite((dir / "object_mask.png").string(), labelMask(s, {1, 2, 4}));
  cv::imwrite((dir / "part_mask.png").string(), labelMask(s, {2, 4}));
}

bool insideBox(const Eigen::Vector3f& p, const AxisBox& b, double margin) {
  for (int a = 0; a < 3; ++a) {
    if (p[a] < b.lo[a] - margin || p[a] > b.hi[a] + margin) return false;
  }
  return true;
}

}  // namespace unidiff::test
