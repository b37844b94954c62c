#pragma once
// Headless pictures of a running simulation from the scene camera (OpenCV
// only): the table and the objects as filled triangles with Lambert shading
// in painter's order, the robot's collision shapes as wireframes.
#include <opencv2/core.hpp>

#include "unidiff/sim/grasp_execution.hpp"

namespace unidiff {

/// The simulation's current state seen by the scene's camera.
cv::Mat3b renderFrame(const GraspSimulation& sim);

}  // namespace unidiff
