#pragma once
// The one description of the gripper (models/baxter/gripper.json) that every
// component reads: collision, the diffusion's gripper points, simulation,
// training and rendering. Immutable once loaded.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "unidiff/common/transform.hpp"

namespace unidiff {

/// One collision box of the gripper.
struct GripperBox {
  std::string name;         ///< pad, finger, palm, hand, wrist
  int side = 0;             ///< +1 finger on +y, -1 finger on -y, 0 fixed to the palm
  Eigen::Vector3d size;     ///< full edge lengths (m) along the grasp frame's x y z
  double inner_offset = 0;  ///< moving boxes: gap (m) between the pad face plane and the box's inner face
  double y_centre = 0;      ///< fixed boxes: centre y (m)
  double z_centre = 0;      ///< centre z (m) in the grasp frame
};

class GripperModel {
 public:
  /// Loads and validates a gripper file; throws InputError naming the file.
  static GripperModel load(const std::filesystem::path& file);
  /// The default gripper: modelsDir()/baxter/gripper.json.
  static GripperModel loadDefault();

  const std::string& name() const { return name_; }
  double widthMin() const { return width_min_; }    ///< pad gap fully closed (m)
  double widthMax() const { return width_max_; }    ///< pad gap fully open (m)
  double fingerLength() const { return finger_length_; }
  double pregraspDistance() const { return pregrasp_distance_; }  ///< back-off along -z (m)
  double friction() const { return friction_; }     ///< pad friction coefficient
  double fingerEffort() const { return finger_effort_; }  ///< force limit of each finger (N)
  /// Grasp frame in the URDF's `<arm>_hand` frame.
  const Isometry3& T_hand_grasp() const { return T_hand_grasp_; }
  /// The grasp centre (midway between the pads at half the pad length), grasp frame.
  const Eigen::Vector3d& graspCentre() const { return grasp_centre_; }
  const std::vector<GripperBox>& boxes() const { return boxes_; }

  /// Pose of box `b`'s centre in the grasp frame with the pads `width` apart
  /// (clamped to [widthMin, widthMax]).
  Isometry3 T_grasp_box(const GripperBox& b, double width) const;
  /// The 8 corners of box `b` in the grasp frame at pad gap `width`; corner k
  /// takes the +x half when bit 0 is set, +y for bit 1, +z for bit 2.
  std::array<Eigen::Vector3d, 8> boxCorners(const GripperBox& b, double width) const;
  /// What the open pads close on, in the grasp frame: between the pad faces
  /// (|y| <= widthMax / 2), within the pads' width (x) and length (z);
  /// unbounded in x and z for a gripper without a "pad" box.
  Eigen::AlignedBox3d closingRegion() const;
  /// Centres of the two pad faces (the contact points) in the grasp frame, +y first.
  std::pair<Eigen::Vector3d, Eigen::Vector3d> padCentres(double width) const;

 private:
  std::string name_;
  double width_min_ = 0, width_max_ = 0, finger_length_ = 0, pregrasp_distance_ = 0, friction_ = 0, finger_effort_ = 0;
  Isometry3 T_hand_grasp_ = Isometry3::Identity();
  Eigen::Vector3d grasp_centre_ = Eigen::Vector3d::Zero();
  std::vector<GripperBox> boxes_;
};

}  // namespace unidiff
