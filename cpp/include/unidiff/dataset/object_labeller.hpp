#pragma once
// Labelled grasps for one ground-truth object: sample candidates, label each
// with the runtime's checks, write grasps.npy + labels.npy + labels.json.
#include <cstdint>
#include <filesystem>
#include <map>

#include "unidiff/collision/gripper_collision_model.hpp"
#include "unidiff/dataset/grasp_label.hpp"
#include "unidiff/dataset/grasp_sampler.hpp"

namespace unidiff {

struct ObjectLabelJob {
  std::filesystem::path mesh;       ///< PLY, metres, object frame
  std::filesystem::path parts;      ///< .npy, a part index per face
  std::filesystem::path out_dir;    ///< receives grasps.npy, labels.npy, labels.json
  std::uint64_t seed = 0;
  std::filesystem::path grasps_in;  ///< optional .npy (N,4,4) of T_object_grasp: label these instead of sampling
};

struct LabellerConfig {
  int antipodal = 300;           ///< antipodal candidates per object
  int near_surface = 150;        ///< random near-surface candidates per object
  int hard_negatives = 100;      ///< perturbations of the positives
  double surface_spacing = 0.0015;  ///< m, mean spacing of the surface samples
  SamplerConfig sampler;
  LabelConfig label;
};

struct LabelStats {
  int grasps = 0;
  int positives = 0;
  std::map<int, int> positives_on_part;  ///< positives whose two pads are on this part
  double seconds = 0;
};

/// Labels one object; throws InputError naming a bad input file.
LabelStats labelObject(const GripperCollisionModel& gripper, const ObjectLabelJob& job, const LabellerConfig& cfg);

}  // namespace unidiff
