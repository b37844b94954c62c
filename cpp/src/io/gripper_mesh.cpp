#include "unidiff/io/gripper_mesh.hpp"

#include <fstream>

#include "unidiff/io/atomic_write.hpp"

namespace unidiff {

void writeGripperPly(const std::filesystem::path& file, const GripperModel& gripper, const std::vector<GripperDrawing>& grasps) {
  // Corners as GripperModel::boxCorners numbers them; two triangles per face, outward.
  static const int faces[12][3] = {{0, 2, 3}, {0, 3, 1}, {4, 5, 7}, {4, 7, 6}, {0, 1, 5}, {0, 5, 4},
                                   {2, 6, 7}, {2, 7, 3}, {0, 4, 6}, {0, 6, 2}, {1, 3, 7}, {1, 7, 5}};
  std::vector<std::pair<Eigen::Vector3d, cv::Vec3b>> vertices;
  for (const GripperDrawing& g : grasps) {
    for (const GripperBox& b : gripper.boxes())
      for (const Eigen::Vector3d& p : gripper.boxCorners(b, g.width)) vertices.emplace_back(g.T_frame_grasp * p, g.rgb);
  }
  const std::size_t boxes = vertices.size() / 8;
  writeAtomically(file, [&](const std::filesystem::path& tmp) {
    std::ofstream out(tmp);
    out << "ply\nformat ascii 1.0\ncomment UniDiffGrasp gripper boxes, metres, the frame of scene.ply\n"
        << "element vertex " << vertices.size() << "\nproperty float x\nproperty float y\nproperty float z\n"
        << "property uchar red\nproperty uchar green\nproperty uchar blue\n"
        << "element face " << 12 * boxes << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (const auto& [p, c] : vertices) {
      out << static_cast<float>(p.x()) << ' ' << static_cast<float>(p.y()) << ' ' << static_cast<float>(p.z()) << ' '
          << int(c[0]) << ' ' << int(c[1]) << ' ' << int(c[2]) << '\n';
    }
    for (std::size_t b = 0; b < boxes; ++b)
      for (const auto& f : faces) out << "3 " << 8 * b + f[0] << ' ' << 8 * b + f[1] << ' ' << 8 * b + f[2] << '\n';
    return static_cast<bool>(out.flush());
  });
}

}  // namespace unidiff
