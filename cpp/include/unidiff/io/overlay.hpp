#pragma once
// Pictures of what the planner saw and chose, drawn into the scene image.
#include <vector>

#include <opencv2/core.hpp>

#include "unidiff/io/camera.hpp"
#include "unidiff/io/scene_cloud.hpp"
#include "unidiff/robot/gripper.hpp"

namespace unidiff {

/// The scene as an image: the cloud's colours, or its depth shaded in grey.
cv::Mat3b sceneImage(const SceneScan& scan, const Camera& camera);

/// Projects base-frame points into `image` as dots of `colour` (BGR).
void drawPoints(cv::Mat3b& image, const Cloud& points_base, const Camera& camera, const cv::Scalar& colour, int radius = 1);

/// Draws the gripper's collision boxes (pads, fingers, palm, hand; not the
/// wrist) at `T_base_grasp` with the pads `width` apart as projected
/// wireframes, and its grasp centre as a dot.
void drawGripper(cv::Mat3b& image, const GripperModel& gripper, const Isometry3& T_base_grasp, double width,
                 const Camera& camera, const cv::Scalar& colour, int thickness = 2);

/// Copies the region around `points_base` (their projected bounding box,
/// enlarged by `margin` of its size), magnified, into the image's lower-left
/// corner with a frame: a close-up of the object next to the whole scene.
void addInset(cv::Mat3b& image, const Cloud& points_base, const Camera& camera, double margin = 0.6, int size = 400);

}  // namespace unidiff
