#include "unidiff/energy/energy_weights.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>

#include "unidiff/common/crc32.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/common/paths.hpp"

namespace unidiff {

namespace {

constexpr char kMagic[8] = {'U', 'D', 'G', 'E', 'N', 'R', 'G', '1'};
constexpr int kFormatVersion = 1;
constexpr const char* kArchitecture = "local_query_mlp";

struct TensorView {
  std::vector<long> shape;
  const float* data = nullptr;
};

class TensorTable {
 public:
  TensorTable(const Json& entries, const std::vector<float>& data, const std::string& input) : input_(input) {
    for (const Json& e : entries) {
      const std::string name = requireString(e, "name", input);
      TensorView v;
      long count = 1;
      for (const Json& d : requireKey(e, "shape", input)) {
        if (!d.is_number_integer() || d.get<long>() < 0) throw InputError(input, "tensor " + name + ": bad shape");
        v.shape.push_back(d.get<long>());
        count *= v.shape.back();
      }
      const Json& off = requireKey(e, "offset", input);
      if (!off.is_number_integer() || off.get<long>() < 0 ||
          static_cast<std::size_t>(off.get<long>() + count) > data.size()) {
        throw InputError(input, "tensor " + name + " lies outside the data");
      }
      v.data = data.data() + off.get<long>();
      tensors_[name] = v;
    }
  }

  /// The tensor `name` as a rows x cols row-major matrix; checks the shape.
  Eigen::MatrixXf matrix(const std::string& name, long rows, long cols) const {
    const TensorView& v = get(name);
    const bool ok = (v.shape.size() == 2 && v.shape[0] == rows && v.shape[1] == cols) ||
                    (cols == 1 && v.shape.size() == 1 && v.shape[0] == rows);
    if (!ok) {
      throw InputError(input_, "tensor " + name + " has shape " + shapeText(v.shape) + ", the model needs [" +
                                   std::to_string(rows) + ", " + std::to_string(cols) + "]");
    }
    Eigen::MatrixXf m(rows, cols);
    for (long r = 0; r < rows; ++r)
      for (long c = 0; c < cols; ++c) m(r, c) = v.data[r * cols + c];
    return m;
  }

  DenseLayer dense(const std::string& name, long in, bool silu) const {
    const TensorView& w = get(name + ".weight");
    if (w.shape.size() != 2 || w.shape[1] != in) {
      throw InputError(input_, "tensor " + name + ".weight has shape " + shapeText(w.shape) + ", expected [*, " +
                                   std::to_string(in) + "]");
    }
    DenseLayer d;
    d.W = matrix(name + ".weight", w.shape[0], in);
    d.b = matrix(name + ".bias", w.shape[0], 1);
    d.silu = silu;
    return d;
  }

 private:
  const TensorView& get(const std::string& name) const {
    const auto it = tensors_.find(name);
    if (it == tensors_.end()) throw InputError(input_, "tensor " + name + " is missing");
    return it->second;
  }
  static std::string shapeText(const std::vector<long>& s) {
    std::string t = "[";
    for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
    return t + "]";
  }
  std::string input_;
  std::map<std::string, TensorView> tensors_;
};

int requireInt(const Json& doc, const std::string& key, const std::string& input) {
  const double v = requireNumber(doc, key, input);
  if (v != std::floor(v) || v < 1 || v > 1e6) throw InputError(input, "field " + key + " must be a positive integer");
  return static_cast<int>(v);
}

}  // namespace

float EnergyModelInfo::sigma(float k) const { return sigma_min * std::pow(sigma_max / sigma_min, k); }

std::filesystem::path defaultEnergyWeightsPath() { return modelsDir() / "energy" / "energy.bin"; }

EnergyWeights loadEnergyWeights(const std::filesystem::path& file, const std::string& expected_gripper) {
  const std::string input = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(input, "cannot open the energy weights file");
  const std::vector<char> raw((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (raw.size() < 12 || std::memcmp(raw.data(), kMagic, sizeof kMagic) != 0) {
    throw InputError(input, "not an energy weights file (no UDGENRG1 magic)");
  }
  std::uint32_t header_len = 0;
  std::memcpy(&header_len, raw.data() + 8, 4);
  if (12 + static_cast<std::size_t>(header_len) > raw.size()) throw InputError(input, "truncated in the header");
  Json h;
  try {
    h = Json::parse(raw.begin() + 12, raw.begin() + 12 + header_len);
  } catch (const Json::exception& e) {
    throw InputError(input, std::string("header is not JSON: ") + e.what());
  }
  if (requireString(h, "type", input) != "unidiffgrasp.energy") throw InputError(input, "header type is not unidiffgrasp.energy");
  const double version = requireNumber(h, "format_version", input);
  if (version != kFormatVersion) {
    throw InputError(input, "format version " + std::to_string(static_cast<int>(version)) + ", this build reads " +
                                std::to_string(kFormatVersion));
  }
  if (requireString(h, "architecture", input) != kArchitecture) {
    throw InputError(input, "architecture " + h["architecture"].get<std::string>() + ", this build computes " + kArchitecture);
  }
  const double floats = requireNumber(h, "data_floats", input);
  const std::size_t data_bytes = raw.size() - 12 - header_len;
  if (floats < 0 || data_bytes != static_cast<std::size_t>(floats) * 4) {
    throw InputError(input, "truncated or padded: the header announces " + std::to_string(static_cast<long long>(floats) * 4) +
                                " bytes of weights, the file holds " + std::to_string(data_bytes));
  }
  const char* data_begin = raw.data() + 12 + header_len;
  const double crc = requireNumber(h, "crc32", input);
  if (crc32(data_begin, data_bytes) != static_cast<std::uint32_t>(crc)) throw InputError(input, "weights checksum mismatch (corrupt file)");
  std::vector<float> data(static_cast<std::size_t>(floats));
  std::memcpy(data.data(), data_begin, data_bytes);
  for (float v : data)
    if (!std::isfinite(v)) throw InputError(input, "weights contain NaN or infinity");

  EnergyWeights w;
  EnergyModelInfo& info = w.info;
  info.gripper = requireString(h, "gripper", input);
  if (!expected_gripper.empty() && info.gripper != expected_gripper) {
    throw InputError(input, "trained for gripper " + info.gripper + ", the robot has " + expected_gripper);
  }
  info.scale_m = requireNumber(requireKey(h, "normalisation", input), "scale_m", input);
  const Json& m = requireKey(h, "model", input);
  info.radius = static_cast<float>(requireNumber(m, "radius", input));
  info.neighbours = requireInt(m, "neighbours", input);
  info.far_radius = static_cast<float>(requireNumber(m, "far_radius", input));
  info.sigma_min = static_cast<float>(requireNumber(m, "sigma_min", input));
  info.sigma_max = static_cast<float>(requireNumber(m, "sigma_max", input));
  info.rotation_scale = m.contains("rotation_scale") ? static_cast<float>(requireNumber(m, "rotation_scale", input)) : 1.0f;
  info.voxel = static_cast<float>(requireNumber(m, "voxel", input));
  info.max_points = requireInt(m, "max_points", input);
  info.time_frequencies = requireInt(m, "time_frequencies", input);
  // 0 (or absent): the point MLP reads offsets only.
  if (m.contains("normal_neighbours") && requireNumber(m, "normal_neighbours", input) != 0.0) {
    info.normal_neighbours = requireInt(m, "normal_neighbours", input);
  }
  if (!(info.scale_m > 0) || !(info.radius > 0) || !(info.sigma_min > 0) || !(info.sigma_max > info.sigma_min) ||
      !(info.voxel > 0) || !(info.rotation_scale > 0)) {
    throw InputError(input, "model hyper-parameters out of range");
  }
  info.provenance = h.value("provenance", Json::object());
  const int queries = requireInt(m, "queries", input);
  const int hidden = requireInt(m, "point_hidden", input);
  const int features = requireInt(m, "point_features", input);

  const TensorTable t(requireKey(h, "tensors", input), data, input);
  w.query_points = t.matrix("query_points", queries, 3).transpose();
  w.grasp_centre = t.matrix("grasp_centre", 3, 1);
  w.point1 = t.dense("point1", info.pointInputs(), true);
  w.point2 = t.dense("point2", hidden, true);
  if (w.point1.W.rows() != hidden || w.point2.W.rows() != features) throw InputError(input, "point MLP sizes disagree with the header");
  long width = static_cast<long>(queries) * (features + 1) + 2L * info.time_frequencies;
  for (const Json& hidden_size : requireKey(m, "head_hidden", input)) {
    w.head.push_back(t.dense("head" + std::to_string(w.head.size()), width, true));
    if (w.head.back().W.rows() != hidden_size.get<long>()) throw InputError(input, "head sizes disagree with the header");
    width = w.head.back().W.rows();
  }
  w.out = t.dense("out", width, false);
  if (w.out.W.rows() != 1) throw InputError(input, "the output layer must give one value");
  return w;
}

}  // namespace unidiff
