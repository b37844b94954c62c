#include "unidiff/io/scene_cloud.hpp"

#include <cmath>
#include <fstream>
#include <cstring>
#include <limits>
#include <optional>
#include <vector>
#include <string>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/console/print.h>
#include <pcl/io/ply_io.h>

#include "unidiff/common/error.hpp"
#include "unidiff/io/png.hpp"

namespace unidiff {

namespace {

bool hasField(const pcl::PCLPointCloud2& blob, const std::string& name) {
  for (const auto& f : blob.fields) {
    if (f.name == name) return true;
  }
  return false;
}

/// What the PLY header says about the vertices.
struct PlyLayout {
  std::string format;             ///< "ascii", "binary_little_endian", ...
  long long vertices = -1;
  long long bytes_per_vertex = 0;  ///< when fixed_size
  bool fixed_size = true;          ///< only scalar properties of known types
  int elements = 0;                ///< element declarations (PCL's organized files add range_grid, camera)
  long long cols = 0, rows = 0;    ///< obj_info num_cols / num_rows (organized), 0 if absent
  std::streamoff body_start = 0;
  struct Property {
    std::string name, type;
    int offset = 0;
  };
  std::vector<Property> properties;
  const Property* find(const std::string& name) const {
    for (const auto& p : properties)
      if (p.name == name) return &p;
    return nullptr;
  }
};

int typeSize(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" || type == "float32") return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

/// Parses the header and checks that a binary body is big enough for the
/// declared vertices (PCL does not always notice a truncated binary body).
PlyLayout readHeader(const std::filesystem::path& file, const std::string& name) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  std::getline(in, line);
  if (line.rfind("ply", 0) != 0) throw InputError(name, "not a PLY file (no 'ply' magic line)");
  PlyLayout L;
  bool in_vertex = false;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("format", 0) == 0) L.format = line.size() > 7 ? line.substr(7, line.find(' ', 7) - 7) : "";
    if (line.rfind("obj_info num_cols", 0) == 0) L.cols = std::atoll(line.c_str() + 17);
    if (line.rfind("obj_info num_rows", 0) == 0) L.rows = std::atoll(line.c_str() + 17);
    if (line.rfind("element", 0) == 0) {
      ++L.elements;
      in_vertex = line.rfind("element vertex", 0) == 0;
      if (in_vertex) {
        try {
          L.vertices = std::stoll(line.substr(15));
        } catch (...) {
          throw InputError(name, "corrupt PLY header: bad vertex count");
        }
      }
    }
    if (in_vertex && line.rfind("property", 0) == 0) {
      if (line.rfind("property list", 0) == 0) {
        L.fixed_size = false;
        continue;
      }
      const std::size_t a = 9, b = line.find(' ', a);
      const std::string type = line.substr(a, b - a);
      const int size = typeSize(type);
      if (size == 0 || b == std::string::npos) {
        L.fixed_size = false;
        continue;
      }
      L.properties.push_back({line.substr(b + 1), type, static_cast<int>(L.bytes_per_vertex)});
      L.bytes_per_vertex += size;
    }
    if (line == "end_header") break;
  }
  if (line != "end_header") throw InputError(name, "corrupt PLY header: no end_header");
  if (L.vertices < 0) throw InputError(name, "corrupt PLY header: no vertex element");
  if (L.vertices == 0) throw InputError(name, "the PLY has zero vertices");
  L.body_start = in.tellg();
  if (L.format.find("binary") != std::string::npos && L.fixed_size) {
    const auto size = static_cast<long long>(std::filesystem::file_size(file));
    if (size - L.body_start < L.vertices * L.bytes_per_vertex) {
      throw InputError(name, "truncated PLY: header declares " + std::to_string(L.vertices) + " vertices but the body holds " +
                                 std::to_string((size - L.body_start) / std::max(1LL, L.bytes_per_vertex)));
    }
  }
  return L;
}

float readScalar(const char* p, const std::string& type) {
  if (type == "float" || type == "float32") {
    float v;
    std::memcpy(&v, p, 4);
    return v;
  }
  double v;
  std::memcpy(&v, p, 8);
  return static_cast<float>(v);
}

/// Binary little-endian PLY with one element, the vertices, one per pixel
/// when organized, with float or double x, y, z (and optionally uchar red,
/// green, blue), as the synthetic scenes and most RGB-D exporters write it:
/// read directly, about five times faster than through PCL. nullopt for any
/// other kind (PCL's organized files keep only valid vertices and map pixels
/// through a range_grid element: those go through PCL).
std::optional<SceneScan> readBinaryFast(const std::filesystem::path& file, const PlyLayout& L) {
  if (L.format != "binary_little_endian" || !L.fixed_size || L.elements != 1) return std::nullopt;
  const PlyLayout::Property* xyz[3] = {L.find("x"), L.find("y"), L.find("z")};
  for (const auto* p : xyz)
    if (!p || (p->type != "float" && p->type != "float32" && p->type != "double" && p->type != "float64")) return std::nullopt;
  const PlyLayout::Property* rgb[3] = {L.find("red"), L.find("green"), L.find("blue")};
  bool colour = true;
  for (const auto* p : rgb) colour = colour && p && (p->type == "uchar" || p->type == "uint8");
  std::ifstream in(file, std::ios::binary);
  in.seekg(L.body_start);
  std::vector<char> body(static_cast<std::size_t>(L.vertices * L.bytes_per_vertex));
  if (!in.read(body.data(), static_cast<std::streamsize>(body.size()))) return std::nullopt;
  SceneScan scan;
  Cloud& cloud = scan.cloud;
  const bool organized = L.cols > 0 && L.rows > 0 && L.cols * L.rows == L.vertices;
  cloud.resize(static_cast<std::size_t>(L.vertices));
  if (organized) {
    cloud.width = static_cast<std::uint32_t>(L.cols);
    cloud.height = static_cast<std::uint32_t>(L.rows);
  }
  if (organized && colour) scan.colour = cv::Mat3b(static_cast<int>(L.rows), static_cast<int>(L.cols));
  for (long long i = 0; i < L.vertices; ++i) {
    const char* v = body.data() + i * L.bytes_per_vertex;
    pcl::PointXYZ& p = cloud.points[static_cast<std::size_t>(i)];
    p.x = readScalar(v + xyz[0]->offset, xyz[0]->type);
    p.y = readScalar(v + xyz[1]->offset, xyz[1]->type);
    p.z = readScalar(v + xyz[2]->offset, xyz[2]->type);
    if (!scan.colour.empty()) {
      auto* px = reinterpret_cast<const unsigned char*>(v);
      scan.colour(static_cast<int>(i / L.cols), static_cast<int>(i % L.cols)) =
          cv::Vec3b(px[rgb[2]->offset], px[rgb[1]->offset], px[rgb[0]->offset]);
    }
  }
  return scan;
}

/// Any PLY PCL reads (ascii, big endian, other layouts).
SceneScan readWithPcl(const std::string& name) {
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // our errors, one line, not PCL's
  pcl::PLYReader reader;
  pcl::PCLPointCloud2 blob;
  if (reader.read(name, blob) < 0) throw InputError(name, "corrupt PLY (PCL could not parse it)");
  if (!hasField(blob, "x") || !hasField(blob, "y") || !hasField(blob, "z")) {
    throw InputError(name, "PLY vertices have no x, y, z properties");
  }
  if (static_cast<std::size_t>(blob.width) * blob.height == 0) throw InputError(name, "the PLY has zero vertices");
  SceneScan scan;
  pcl::fromPCLPointCloud2(blob, scan.cloud);
  const Cloud& cloud = scan.cloud;
  if (cloud.height > 1 && (hasField(blob, "rgb") || hasField(blob, "rgba"))) {
    pcl::PointCloud<pcl::PointXYZRGB> coloured;
    pcl::fromPCLPointCloud2(blob, coloured);
    scan.colour = cv::Mat3b(static_cast<int>(cloud.height), static_cast<int>(cloud.width));
    for (std::size_t i = 0; i < coloured.size(); ++i) {
      const auto& p = coloured.points[i];
      scan.colour(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width)) = cv::Vec3b(p.b, p.g, p.r);
    }
  }
  return scan;
}

}  // namespace

SceneScan readSceneCloud(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(name, "file not found");
  const PlyLayout layout = readHeader(file, name);
  std::optional<SceneScan> fast = readBinaryFast(file, layout);
  SceneScan scan = fast ? std::move(*fast) : readWithPcl(name);
  Cloud& cloud = scan.cloud;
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

SceneScan readDepthImage(const std::filesystem::path& depth, double depth_unit_m, const Camera& camera,
                         const std::optional<std::filesystem::path>& colour) {
  const std::string name = depth.string();
  if (!(depth_unit_m > 0) || !std::isfinite(depth_unit_m)) throw InputError(name, "the depth unit must be positive metres per count");
  const cv::Mat img = readPng(depth);
  if (img.depth() != CV_16U || img.channels() != 1) {
    throw InputError(name, "a depth image must be 16-bit single-channel, this one has " + std::to_string(img.channels()) +
                               " channel(s) of " + std::to_string(8 * img.elemSize1()) + " bits");
  }
  if (img.cols != camera.width || img.rows != camera.height) {
    throw InputError(name, "the depth image is " + std::to_string(img.cols) + " x " + std::to_string(img.rows) +
                               " but the camera is " + std::to_string(camera.width) + " x " + std::to_string(camera.height));
  }
  SceneScan scan;
  Cloud& cloud = scan.cloud;
  cloud.resize(static_cast<std::size_t>(img.total()));
  cloud.width = static_cast<std::uint32_t>(img.cols);
  cloud.height = static_cast<std::uint32_t>(img.rows);
  constexpr float nan = std::numeric_limits<float>::quiet_NaN();
  std::size_t valid = 0;
  for (int v = 0; v < img.rows; ++v) {
    const auto* row = img.ptr<std::uint16_t>(v);
    for (int u = 0; u < img.cols; ++u) {
      pcl::PointXYZ& p = cloud.points[static_cast<std::size_t>(v) * img.cols + u];
      if (row[u] == 0) {
        p.x = p.y = p.z = nan;
        continue;
      }
      const double z = row[u] * depth_unit_m;
      p.x = static_cast<float>(z * (u - camera.cx) / camera.fx);
      p.y = static_cast<float>(z * (v - camera.cy) / camera.fy);
      p.z = static_cast<float>(z);
      ++valid;
    }
  }
  if (valid == 0) throw InputError(name, "the depth image has no valid pixel (all zero)");
  cloud.is_dense = valid == cloud.size();
  if (colour) {
    const std::string cname = colour->string();
    const cv::Mat3b rgb = readPngColour(*colour);
    if (rgb.cols != img.cols || rgb.rows != img.rows) {
      throw InputError(cname, "the colour image is " + std::to_string(rgb.cols) + " x " + std::to_string(rgb.rows) +
                                  " but the depth image is " + std::to_string(img.cols) + " x " + std::to_string(img.rows));
    }
    scan.colour = rgb;
  }
  return scan;
}

SceneScan readScene(const SceneSource& source, const Camera& camera) {
  if (source.file.extension() == ".png" || source.file.extension() == ".PNG") {
    return readDepthImage(source.file, source.depth_unit_m, camera, source.colour);
  }
  return readSceneCloud(source.file);
}

std::size_t countValid(const Cloud& cloud) {
  std::size_t n = 0;
  for (const auto& p : cloud.points) n += std::isfinite(p.z) ? 1 : 0;
  return n;
}

}  // namespace unidiff
