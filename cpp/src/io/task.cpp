#include "unidiff/io/task.hpp"

#include "unidiff/common/error.hpp"
#include "unidiff/io/json_file.hpp"

namespace unidiff {

const char* toString(ArmMode m) { return m == ArmMode::Single ? "single" : "dual"; }

ArmMode parseArmMode(const std::string& s, const std::string& input) {
  if (s == "single") return ArmMode::Single;
  if (s == "dual") return ArmMode::Dual;
  throw InputError(input, "mode is '" + s + "', expected 'single' or 'dual'");
}

namespace {

std::filesystem::path resolve(const std::filesystem::path& dir, const std::string& p) {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : dir / path;
}

std::vector<std::string> stringList(const Json& doc, const std::string& key, const std::string& in) {
  const Json& v = requireKey(doc, key, in);
  if (!v.is_array()) throw InputError(in, "field '" + key + "' must be a list of strings");
  std::vector<std::string> out;
  for (const Json& x : v) {
    if (!x.is_string()) throw InputError(in, "field '" + key + "' must be a list of strings");
    out.push_back(x.get<std::string>());
  }
  return out;
}

}  // namespace

Task loadTask(const std::filesystem::path& file) {
  const std::string in = file.string();
  const Json doc = readJsonFile(file);
  requireTypeVersion(doc, Task::kType, Task::kVersion, in);
  const std::filesystem::path dir = std::filesystem::absolute(file).parent_path();

  Task t;
  t.id = requireString(doc, "id", in);
  if (t.id.empty()) throw InputError(in, "field 'id' is empty");
  t.instruction = requireString(doc, "instruction", in);
  t.object = requireString(doc, "object", in);
  t.parts = stringList(doc, "parts", in);
  t.mode = parseArmMode(requireString(doc, "mode", in), in + " (field 'mode')");
  t.scene = resolve(dir, requireString(doc, "scene", in));
  if (doc.contains("rgb") && !doc.at("rgb").is_null()) t.rgb = resolve(dir, requireString(doc, "rgb", in));
  if (doc.contains("depth_unit_m") && !doc.at("depth_unit_m").is_null()) {
    t.depth_unit_m = requireNumber(doc, "depth_unit_m", in);
    if (!(t.depth_unit_m > 0)) throw InputError(in, "field 'depth_unit_m' must be positive");
  }
  if (doc.contains("object_mask") && !doc.at("object_mask").is_null()) {
    t.object_mask = resolve(dir, requireString(doc, "object_mask", in));
  }
  for (const std::string& m : stringList(doc, "part_masks", in)) t.part_masks.push_back(resolve(dir, m));
  if (t.part_masks.empty() || t.part_masks.size() > 2) {
    throw InputError(in, "field 'part_masks' must name one or two masks");
  }
  if (doc.contains("camera") && !doc.at("camera").is_null()) t.camera = cameraFromJson(doc.at("camera"), in);
  return t;
}

}  // namespace unidiff
