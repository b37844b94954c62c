#include "unidiff/io/camera.hpp"

#include "unidiff/common/error.hpp"
#include "unidiff/common/paths.hpp"

namespace unidiff {

std::optional<Eigen::Vector2d> Camera::project(const Eigen::Vector3d& p) const {
  if (!(p.z() > 1e-9)) return std::nullopt;
  return Eigen::Vector2d(fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy);
}

Camera cameraFromJson(const Json& j, const std::string& input) {
  const std::string where = input + " (camera)";
  Camera c;
  c.fx = requireNumber(j, "fx", where);
  c.fy = requireNumber(j, "fy", where);
  c.cx = requireNumber(j, "cx", where);
  c.cy = requireNumber(j, "cy", where);
  c.width = static_cast<int>(requireNumber(j, "width", where));
  c.height = static_cast<int>(requireNumber(j, "height", where));
  if (!(c.fx > 0 && c.fy > 0) || c.width <= 0 || c.height <= 0) {
    throw InputError(where, "focal lengths and image size must be positive");
  }
  c.T_base_camera = toIsometry(requireMatrix4(j, "T_base_camera", where), where + " T_base_camera");
  return c;
}

Json cameraToJson(const Camera& c) {
  return Json{{"fx", c.fx}, {"fy", c.fy}, {"cx", c.cx}, {"cy", c.cy}, {"width", c.width}, {"height", c.height},
              {"T_base_camera", matrix4ToJson(c.T_base_camera.matrix())}};
}

Camera loadRigCamera() {
  const auto file = modelsDir() / "baxter" / "rig.json";
  const Json doc = readJsonFile(file);
  requireTypeVersion(doc, "unidiffgrasp.rig", 1, file.string());
  return cameraFromJson(requireKey(doc, "camera", file.string()), file.string());
}

}  // namespace unidiff
