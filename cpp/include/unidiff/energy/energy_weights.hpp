#pragma once
// The exported grasp energy (python/energy_export): a versioned binary file,
// a JSON header naming layers, shapes, gripper and normalisation, then the
// float32 tensors. Loading checks every part of it against the architecture
// this runtime computes.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "unidiff/io/json_file.hpp"

namespace unidiff {

/// One linear layer y = W x + b, optionally followed by SiLU.
struct DenseLayer {
  Eigen::MatrixXf W;  ///< out x in
  Eigen::VectorXf b;  ///< out
  bool silu = true;
};

/// Hyper-parameters of the model, in normalised units (lengths / scale_m).
struct EnergyModelInfo {
  std::string gripper;       ///< gripper description name it was trained for
  double scale_m = 0.1;      ///< one normalised unit in metres
  float radius = 0.12f;      ///< query neighbourhood radius
  int neighbours = 16;       ///< nearest points per query (at most)
  float far_radius = 0.3f;   ///< r0 of the far-field term
  float sigma_min = 0.02f;   ///< noise at k = 0
  float sigma_max = 2.0f;    ///< noise at k = 1
  float rotation_scale = 1.0f;  ///< rotation noise = rotation_scale * sigma(k) radians (1 when the file names none)
  float voxel = 0.06f;       ///< voxel size clouds are down-sampled to
  int max_points = 1536;     ///< clouds are capped at this many points
  int time_frequencies = 4;  ///< sin/cos pairs of the noise-level embedding
  /// 0: the point MLP reads a neighbour's offset (3 inputs); k > 0: also the
  /// 6 entries of m m^T, m its surface normal (from its k nearest cloud
  /// points) in the grasp frame (9 inputs). 0 when the file names none.
  int normal_neighbours = 0;
  Json provenance;           ///< how the weights were made (training steps, time, validation)

  /// sigma(k) = sigma_min (sigma_max / sigma_min)^k.
  float sigma(float k) const;
  /// Inputs of the point MLP per neighbour.
  int pointInputs() const { return normal_neighbours > 0 ? 9 : 3; }
};

struct EnergyWeights {
  EnergyModelInfo info;
  Eigen::Matrix3Xf query_points;  ///< gripper points in the grasp frame (normalised)
  Eigen::Vector3f grasp_centre;   ///< grasp centre in the grasp frame (normalised)
  DenseLayer point1, point2;      ///< shared per-neighbour MLP
  std::vector<DenseLayer> head;   ///< SiLU layers of the head
  DenseLayer out;                 ///< head output (1 x last), no activation
};

/// Reads a weights file. A missing, truncated, corrupt or mismatched file
/// (wrong magic, version, architecture, shapes, or a gripper other than
/// `expected_gripper` when that is not empty) throws InputError naming it.
EnergyWeights loadEnergyWeights(const std::filesystem::path& file, const std::string& expected_gripper = "");

/// models/energy/energy.bin: the shipped weights the binary loads by default.
std::filesystem::path defaultEnergyWeightsPath();

}  // namespace unidiff
