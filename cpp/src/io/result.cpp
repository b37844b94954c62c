#include "unidiff/io/result.hpp"

namespace unidiff {

const char* toString(ResultStatus s) {
  switch (s) {
    case ResultStatus::Ok: return "ok";
    case ResultStatus::NoGrasp: return "no_grasp";
    case ResultStatus::NoModel: return "no_model";
  }
  return "?";
}

Json toJson(const Result& r) {
  Json grasps = Json::array();
  for (const GraspResult& g : r.grasps) {
    Json joints = Json::object(), pre = Json::object();
    for (const auto& [name, q] : g.joint_positions) joints[name] = q;
    for (const auto& [name, q] : g.pregrasp_joint_positions) pre[name] = q;
    Json grasp = {{"arm", g.arm},
                  {"T_base_grasp", matrix4ToJson(g.T_base_grasp.matrix())},
                  {"T_camera_grasp", matrix4ToJson(g.T_camera_grasp.matrix())},
                  {"width", g.width},
                  {"open_width", g.open_width},
                  {"energy", g.energy},
                  {"joint_positions", joints},
                  {"pregrasp_joint_positions", pre},
                  {"part", g.part}};
    if (!g.via_joint_positions.empty()) {
      Json via = Json::object();
      for (const auto& [name, q] : g.via_joint_positions) via[name] = q;
      grasp["via_joint_positions"] = via;
    }
    grasps.push_back(grasp);
  }
  Json candidates = Json::object();
  for (const auto& [stage, n] : r.candidates) candidates[stage] = n;
  Json timing = Json::object();
  for (const auto& [stage, ms] : r.timing_ms)  // a stage run more than once (another batch of samples) sums
    timing[stage] = timing.contains(stage) ? timing[stage].get<double>() + ms : ms;
  Json doc = {{"type", Result::kType}, {"version", Result::kVersion}, {"id", r.id}, {"mode", toString(r.mode)},
              {"status", toString(r.status)}, {"grasps", grasps}, {"candidates", candidates}, {"timing_ms", timing},
              {"grounding", r.grounding}, {"selection", r.selection}};
  if (r.status != ResultStatus::Ok) doc["reason"] = r.reason;
  return doc;
}

void writeResult(const std::filesystem::path& file, const Result& r) { writeJsonFileAtomic(file, toJson(r)); }

}  // namespace unidiff
