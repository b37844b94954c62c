#include "unidiff/io/scene_cloud.hpp"

#include <cmath>
#include <fstream>
#include <limits>
#include <string>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/console/print.h>
#include <pcl/io/ply_io.h>

#include "unidiff/common/error.hpp"

namespace unidiff {

namespace {

bool hasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields) {
    if (f.name == name) return true;
  }
  return false;
}

/// The header's declared vertex count, and whether the body is big enough for
/// it (PCL does not always notice a truncated binary body).
void checkHeader(const std::filesystem::path& file, const std::string& name) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) throw InputError(name, "not a PLY file (no 'ply' magic line)");
  long long vertices = -1;
  std::string format;
  long long bytes_per_vertex = 0;
  bool in_vertex = false;
  bool fixed_size = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("format", 0) == 0) format = line;
    if (line.rfind("element", 0) == 0) {
      in_vertex = line.rfind("element vertex", 0) == 0;
      if (in_vertex) {
        try {
          vertices = std::stoll(line.substr(15));
        } catch (...) {
          throw InputError(name, "corrupt PLY header: bad vertex count");
        }
      }
    }
    if (in_vertex && line.rfind("property", 0) == 0) {
      if (line.rfind("property list", 0) == 0) fixed_size = false;
      const std::string type = line.substr(9, line.find(' ', 9) - 9);
      if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") bytes_per_vertex += 1;
      else if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") bytes_per_vertex += 2;
      else if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" || type == "float32") bytes_per_vertex += 4;
      else if (type == "double" || type == "float64") bytes_per_vertex += 8;
      else fixed_size = false;
    }
    if (line == "end_header") break;
  }
  if (line != "end_header") throw InputError(name, "corrupt PLY header: no end_header");
  if (vertices < 0) throw InputError(name, "corrupt PLY header: no vertex element");
  if (vertices == 0) throw InputError(name, "the PLY has zero vertices");
  if (format.find("binary") != std::string::npos && fixed_size) {
    const auto body_start = static_cast<long long>(in.tellg());
    const auto size = static_cast<long long>(std::filesystem::file_size(file));
    if (size - body_start < vertices * bytes_per_vertex) {
      throw InputError(name, "truncated PLY: header declares " + std::to_string(vertices) + " vertices but the body holds " +
                                 std::to_string((size - body_start) / std::max(1LL, bytes_per_vertex)));
    }
  }
}

}  // namespace

SceneScan readSceneCloud(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(name, "file not found");
  checkHeader(file, name);

  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // our errors, one line, not PCL's
  pcl::PLYReader reader;
  pcl::PCLPointCloud2 blob;
  if (reader.read(name, blob) < 0) throw InputError(name, "corrupt PLY (PCL could not parse it)");
  if (!hasField(blob, "x") || !hasField(blob, "y") || !hasField(blob, "z")) {
    throw InputError(name, "PLY vertices have no x, y, z properties");
  }
  if (static_cast<std::size_t>(blob.width) * blob.height == 0) throw InputError(name, "the PLY has zero vertices");

  SceneScan scan;
  Cloud& cloud = scan.cloud;
  pcl::fromPCLPointCloud2(blob, cloud);
  if (cloud.height > 1 && (hasField(blob, "rgb") || hasField(blob, "rgba"))) {
    pcl::PointCloud<pcl::PointXYZRGB> coloured;
    pcl::fromPCLPointCloud2(blob, coloured);
    scan.colour = cv::Mat3b(static_cast<int>(cloud.height), static_cast<int>(cloud.width));
    for (std::size_t i = 0; i < coloured.size(); ++i) {
      const auto& p = coloured.points[i];
      scan.colour(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width)) = cv::Vec3b(p.b, p.g, p.r);
    }
  }
  if (cloud.empty()) throw InputError(name, "the PLY has zero vertices");
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  bool dense = true;
  for (auto& p : cloud.points) {
    const bool zero = p.x == 0.f && p.y == 0.f && p.z == 0.f;
    if (zero || !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) {
      p.x = p.y = p.z = nan;
      dense = false;
    }
  }
  cloud.is_dense = dense;
  return scan;
}

std::size_t countValid(const Cloud& cloud) {
  std::size_t n = 0;
  for (const auto& p : cloud.points) n += std::isfinite(p.z) ? 1 : 0;
  return n;
}

}  // namespace unidiff
