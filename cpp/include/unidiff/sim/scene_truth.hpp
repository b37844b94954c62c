#pragma once
// A scene's ground truth as the simulation needs it: DIR/gt/gt.json
// (unidiffgrasp.scene_gt v1) with the table, the camera and every object's
// triangle mesh, already in the base frame.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "unidiff/dataset/labelled_mesh.hpp"
#include "unidiff/io/camera.hpp"

namespace unidiff {

struct TableTruth {
  double top_z = 0;                                   ///< height of the top face (m, base frame)
  Eigen::Vector2d centre_xy = Eigen::Vector2d::Zero();  ///< (m)
  Eigen::Vector2d size_xy = Eigen::Vector2d::Zero();    ///< full edge lengths (m)
  double thickness = 0;                               ///< (m)
};

/// A hollow object meshed closed (for the camera, a kettle with its lid on):
/// its mass is a wall of this thickness and material over the mesh's surface,
/// not the enclosed volume at SimConfig::object_density.
struct ShellTruth {
  double wall = 0;     ///< m
  double density = 0;  ///< kg/m^3
};

struct ObjectTruth {
  std::string role;         ///< "target" | "distractor" | "support" (a stand the target rests on; static)
  std::string category;     ///< e.g. "mug" (may be empty)
  std::filesystem::path mesh_file;
  LabelledMesh mesh;        ///< vertices in the base frame (m)
  Eigen::Vector3d colour = Eigen::Vector3d(160, 160, 160);  ///< RGB 0..255, for drawing
  std::optional<ShellTruth> shell;  ///< gt.json "shell": {"wall", "density"}; absent: the mesh models the walls
};

struct SceneTruth {
  std::filesystem::path dir;  ///< the scene folder
  TableTruth table;
  Camera camera;
  std::vector<ObjectTruth> objects;
  std::size_t target = 0;     ///< index of the (first) object with role "target"
};

/// Reads `dir`/gt/gt.json and the meshes it names. Throws InputError naming
/// the folder, gt.json or the mesh for a missing folder or file, a wrong
/// type/version, a missing field, no target object, a mesh frame other than
/// "base", a mesh that does not load, or a "shell" whose wall or density is
/// not a positive number.
SceneTruth loadSceneTruth(const std::filesystem::path& dir);

}  // namespace unidiff
