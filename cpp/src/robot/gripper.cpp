#include "unidiff/robot/gripper.hpp"

#include <algorithm>
#include <limits>

#include "unidiff/common/error.hpp"
#include "unidiff/common/paths.hpp"
#include "unidiff/io/json_file.hpp"

namespace unidiff {

GripperModel GripperModel::load(const std::filesystem::path& file) {
  const std::string in = file.string();
  const Json doc = readJsonFile(file);
  requireTypeVersion(doc, "unidiffgrasp.gripper", 1, in);

  GripperModel g;
  g.name_ = requireString(doc, "name", in);
  g.width_min_ = requireNumber(doc, "width_min", in);
  g.width_max_ = requireNumber(doc, "width_max", in);
  g.finger_length_ = requireNumber(doc, "finger_length", in);
  g.pregrasp_distance_ = requireNumber(doc, "pregrasp_distance", in);
  g.friction_ = requireNumber(doc, "friction", in);
  g.finger_effort_ = requireNumber(doc, "finger_effort", in);
  if (!(g.finger_effort_ > 0)) throw InputError(in, "finger_effort must be positive");
  if (!(g.width_min_ > 0 && g.width_max_ > g.width_min_)) throw InputError(in, "need 0 < width_min < width_max");
  g.T_hand_grasp_.translation() = requireVector(doc, "T_hand_grasp_xyz", in, 3);
  g.grasp_centre_ = requireVector(doc, "grasp_centre", in, 3);

  const Json& boxes = requireKey(requireKey(doc, "collision", in), "boxes", in);
  if (!boxes.is_array() || boxes.empty()) throw InputError(in, "collision.boxes must be a non-empty list");
  for (const Json& jb : boxes) {
    GripperBox b;
    b.name = requireString(jb, "name", in);
    const Json& side = requireKey(jb, "side", in);
    if (!side.is_number_integer() || std::abs(side.get<int>()) > 1) throw InputError(in, "box 'side' must be -1, 0 or 1");
    b.side = side.get<int>();
    b.size = requireVector(jb, "size", in, 3);
    if ((b.size.array() <= 0).any()) throw InputError(in, "box '" + b.name + "' has a non-positive size");
    b.z_centre = requireNumber(jb, "z_centre", in);
    if (b.side != 0) {
      b.inner_offset = requireNumber(jb, "inner_offset", in);
    } else {
      b.y_centre = requireNumber(jb, "y_centre", in);
    }
    g.boxes_.push_back(std::move(b));
  }
  return g;
}

GripperModel GripperModel::loadDefault() { return load(modelsDir() / "baxter" / "gripper.json"); }

std::array<Eigen::Vector3d, 8> GripperModel::boxCorners(const GripperBox& b, double width) const {
  const Isometry3 T = T_grasp_box(b, width);
  std::array<Eigen::Vector3d, 8> c;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d s((k & 1) ? 0.5 : -0.5, (k & 2) ? 0.5 : -0.5, (k & 4) ? 0.5 : -0.5);
    c[static_cast<std::size_t>(k)] = T * Eigen::Vector3d(s.cwiseProduct(b.size));
  }
  return c;
}

Isometry3 GripperModel::T_grasp_box(const GripperBox& b, double width) const {
  const double w = std::clamp(width, width_min_, width_max_);
  Isometry3 t = Isometry3::Identity();
  const double y = b.side == 0 ? b.y_centre : b.side * (w / 2 + b.inner_offset + b.size.y() / 2);
  t.translation() = Eigen::Vector3d(0, y, b.z_centre);
  return t;
}

Eigen::AlignedBox3d GripperModel::closingRegion() const {
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::Vector3d half(inf, width_max_ / 2, inf), centre = Eigen::Vector3d::Zero();
  for (const GripperBox& b : boxes_) {
    if (b.name != "pad") continue;
    half.x() = b.size.x() / 2;
    half.z() = b.size.z() / 2;
    centre.z() = b.z_centre;
  }
  return Eigen::AlignedBox3d(centre - half, centre + half);
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> GripperModel::padCentres(double width) const {
  const double w = std::clamp(width, width_min_, width_max_);
  const double z = grasp_centre_.z();
  return {Eigen::Vector3d(0, w / 2, z), Eigen::Vector3d(0, -w / 2, z)};
}

}  // namespace unidiff
