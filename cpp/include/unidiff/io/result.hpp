#pragma once
// result.json (type unidiffgrasp.result, version 1): what the planner chose.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "unidiff/common/transform.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/io/task.hpp"

namespace unidiff {

enum class ResultStatus { Ok, NoGrasp, NoModel };
const char* toString(ResultStatus s);

struct GraspResult {
  std::string arm;                ///< "left" | "right"
  Isometry3 T_base_grasp = Isometry3::Identity();
  Isometry3 T_camera_grasp = Isometry3::Identity();
  double width = 0;               ///< m, pad gap expected at contact
  double open_width = 0;          ///< m, opening the gripper approaches with
  double energy = 0;
  std::vector<std::pair<std::string, double>> joint_positions;  ///< rad, by joint name, at the grasp
  std::vector<std::pair<std::string, double>> pregrasp_joint_positions;  ///< rad, at the pre-grasp
  std::vector<std::pair<std::string, double>> via_joint_positions;  ///< rad, at the via pose; empty: none
  int part = 0;                   ///< index of the target region
};

struct Result {
  static constexpr const char* kType = "unidiffgrasp.result";
  static constexpr int kVersion = 1;

  std::string id;
  ArmMode mode = ArmMode::Single;
  ResultStatus status = ResultStatus::NoGrasp;
  std::string reason;             ///< why there is no grasp (status != ok)
  std::vector<GraspResult> grasps;  ///< best first
  std::vector<std::pair<std::string, long long>> candidates;  ///< count after each stage
  std::vector<std::pair<std::string, double>> timing_ms;      ///< per stage
  Json grounding = Json::object();  ///< what grounding produced (point counts, regions)
  Json selection = Json::object();  ///< what the selection measured (dual arm: the pair's epsilon and distance)
};

Json toJson(const Result& r);
/// Writes the result whole or not at all.
void writeResult(const std::filesystem::path& file, const Result& r);

}  // namespace unidiff
