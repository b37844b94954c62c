#pragma once
// A scene whose truth is known exactly, ray-cast analytically for the tests:
// the rig camera looking at a table with a box-shaped "body" and a box-shaped
// "handle" on its +y side, plus an optional distractor box.
#include <filesystem>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "unidiff/io/camera.hpp"
#include "unidiff/io/scene_cloud.hpp"

namespace unidiff::test {

struct AxisBox {
  Eigen::Vector3d lo, hi;  ///< base frame (m)
  int label = 0;           ///< 1 body, 2 handle, 3 distractor, 4 second handle
};

struct BoxScene {
  Camera camera;               ///< rig camera (1280x720)
  double table_z = -0.15;      ///< base frame (m)
  std::vector<AxisBox> boxes;
  Cloud cloud;                 ///< organized, camera frame, NaN where nothing is hit
  cv::Mat1b labels;            ///< 0 none/table, else the box label hit
};

/// A body 8x8x10 cm at (0.7, 0, table) with a 1.5 cm handle on +y, and a
/// distractor box at (0.65, -0.2). With `two_handles`, a second handle on -y.
/// `scale` < 1 renders a smaller image (intrinsics scaled).
BoxScene makeBoxScene(bool two_handles = false, double scale = 1.0);

/// The same geometry ray-cast into a cloud for `camera`.
void rayCast(BoxScene& scene);

/// Mask (255 inside) of the pixels that hit boxes with any of `labels`.
cv::Mat1b labelMask(const BoxScene& scene, const std::vector<int>& labels);

/// Writes scene.ply (binary, organized), object_mask.png and part_mask.png into `dir`.
void writeBoxScene(const BoxScene& scene, const std::filesystem::path& dir);

/// Points of `cloud` (base frame) inside `box` grown by `margin` (m).
bool insideBox(const Eigen::Vector3f& p, const AxisBox& box, double margin);

}  // namespace unidiff::test
