#include "unidiff/sim/scene_truth.hpp"

#include "unidiff/common/error.hpp"
#include "unidiff/io/json_file.hpp"

namespace unidiff {

SceneTruth loadSceneTruth(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) throw InputError(dir.string(), "scene folder not found");
  const std::filesystem::path file = dir / "gt" / "gt.json";
  const std::string input = file.string();
  const Json doc = readJsonFile(file);
  requireTypeVersion(doc, "unidiffgrasp.scene_gt", 1, input);

  SceneTruth s;
  s.dir = dir;
  const Json& table = requireKey(doc, "table", input);
  s.table.top_z = requireNumber(table, "top_z", input + " (table)");
  s.table.centre_xy = requireVector(table, "centre_xy", input + " (table)", 2);
  s.table.size_xy = requireVector(table, "size_xy", input + " (table)", 2);
  s.table.thickness = requireNumber(table, "thickness", input + " (table)");
  if (!(s.table.size_xy.minCoeff() > 0 && s.table.thickness > 0)) throw InputError(input, "table: size and thickness must be positive");
  s.camera = cameraFromJson(requireKey(doc, "camera", input), input);

  const Json& objects = requireKey(doc, "objects", input);
  if (!objects.is_array() || objects.empty()) throw InputError(input, "objects: expected a non-empty list");
  bool have_target = false;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const Json& o = objects[i];
    const std::string where = input + " (objects[" + std::to_string(i) + "])";
    ObjectTruth t;
    t.role = requireString(o, "role", where);
    if (o.contains("category") && o["category"].is_string()) t.category = o["category"].get<std::string>();
    if (o.value("mesh_frame", std::string("base")) != "base") throw InputError(where, "mesh_frame must be \"base\"");
    t.mesh_file = dir / "gt" / requireString(o, "mesh", where);
    t.mesh = LabelledMesh::load(t.mesh_file, dir / "gt" / requireString(o, "face_parts", where));
    if (o.contains("params") && o["params"].contains("colour")) {
      const Eigen::VectorXd c = requireVector(o["params"], "colour", where + " params", 3);
      t.colour = c;
    }
    if (o.contains("shell")) {
      const std::string at = where + " shell";
      t.shell = ShellTruth{requireNumber(o["shell"], "wall", at), requireNumber(o["shell"], "density", at)};
      if (!(t.shell->wall > 0 && t.shell->wall < 0.05 && t.shell->density > 0))
        throw InputError(at, "wall must lie in (0, 0.05) m and density be positive");
    }
    if (t.role == "target" && !have_target) {
      s.target = s.objects.size();
      have_target = true;
    }
    s.objects.push_back(std::move(t));
  }
  if (!have_target) throw InputError(input, "no object has role \"target\"");
  return s;
}

}  // namespace unidiff
