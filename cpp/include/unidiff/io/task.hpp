#pragma once
// task.json (type unidiffgrasp.task, version 1): what the Python layer asks
// the planner to do. Paths are resolved against the task file's folder.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "unidiff/io/camera.hpp"

namespace unidiff {

enum class ArmMode { Single, Dual };
const char* toString(ArmMode m);
/// Parses "single" | "dual"; throws InputError naming `input` otherwise.
ArmMode parseArmMode(const std::string& s, const std::string& input);

struct Task {
  static constexpr const char* kType = "unidiffgrasp.task";
  static constexpr int kVersion = 1;

  std::string id;
  std::string instruction;
  std::string object;                  ///< object category named by the reasoner
  std::vector<std::string> parts;      ///< part names, one per target region
  ArmMode mode = ArmMode::Single;
  std::filesystem::path scene;         ///< scene.ply or depth.png (absolute after loading)
  std::optional<std::filesystem::path> rgb;  ///< colour image of a depth.png scene (field "rgb")
  double depth_unit_m = 0.001;         ///< metres per count of a depth.png scene (field "depth_unit_m")
  std::optional<std::filesystem::path> object_mask;
  std::vector<std::filesystem::path> part_masks;  ///< one or two
  std::optional<Camera> camera;        ///< absent: the rig camera
};

/// Loads and validates a task file; throws InputError naming the file and field.
Task loadTask(const std::filesystem::path& file);

}  // namespace unidiff
