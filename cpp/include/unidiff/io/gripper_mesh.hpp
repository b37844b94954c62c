#pragma once
// Gripper meshes for point-cloud viewers (--grasps-ply): the collision boxes
// of each given grasp as coloured triangles, in the camera frame of scene.ply
// so that both files open together.
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "unidiff/common/transform.hpp"
#include "unidiff/robot/gripper.hpp"

namespace unidiff {

struct GripperDrawing {
  Isometry3 T_frame_grasp = Isometry3::Identity();  ///< the grasp in the output frame
  double width = 0;                                 ///< pad gap (m)
  cv::Vec3b rgb{255, 0, 255};
};

/// Writes an ASCII PLY of the boxes (12 triangles each), whole or not at all.
void writeGripperPly(const std::filesystem::path& file, const GripperModel& gripper, const std::vector<GripperDrawing>& grasps);

}  // namespace unidiff
