#include "unidiff/dataset/labelled_mesh.hpp"

#include <algorithm>
#include <random>

#include <pcl/PolygonMesh.h>
#include <pcl/conversions.h>
#include <pcl/console/print.h>
#include <pcl/io/ply_io.h>

#include "unidiff/common/error.hpp"
#include "unidiff/dataset/npy.hpp"

namespace unidiff {

LabelledMesh LabelledMesh::load(const std::filesystem::path& mesh_ply, const std::filesystem::path& parts_npy) {
  const std::string name = mesh_ply.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(mesh_ply, ec)) throw InputError(name, "file not found");
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::PolygonMesh poly;
  if (pcl::io::loadPLYFile(name, poly) < 0) throw InputError(name, "corrupt PLY mesh");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::fromPCLPointCloud2(poly.cloud, cloud);
  LabelledMesh m;
  m.vertices.resize(static_cast<Eigen::Index>(cloud.size()), 3);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    m.vertices.row(static_cast<Eigen::Index>(i)) = cloud[i].getVector3fMap().cast<double>().transpose();
  }
  m.triangles.resize(static_cast<Eigen::Index>(poly.polygons.size()), 3);
  for (std::size_t f = 0; f < poly.polygons.size(); ++f) {
    const auto& v = poly.polygons[f].vertices;
    if (v.size() != 3) throw InputError(name, "face " + std::to_string(f) + " is not a triangle");
    for (int k = 0; k < 3; ++k) {
      const auto vertex = static_cast<long long>(v[static_cast<std::size_t>(k)]);
      if (vertex < 0 || vertex >= static_cast<long long>(cloud.size())) throw InputError(name, "face index out of range");
      m.triangles(static_cast<Eigen::Index>(f), k) = static_cast<int>(v[static_cast<std::size_t>(k)]);
    }
  }
  if (m.triangles.rows() == 0) throw InputError(name, "mesh has no faces");
  const std::vector<std::int64_t> parts = readNpyIntegers(parts_npy);
  if (parts.size() != poly.polygons.size()) {
    throw InputError(parts_npy.string(), std::to_string(parts.size()) + " labels for " + std::to_string(poly.polygons.size()) + " faces");
  }
  m.face_parts.assign(parts.begin(), parts.end());
  return m;
}

SurfacePoints sampleSurface(const LabelledMesh& mesh, double spacing, std::size_t min_points, std::size_t max_points,
                            std::uint64_t seed) {
  const auto n_faces = static_cast<std::size_t>(mesh.triangles.rows());
  std::vector<double> cumulative(n_faces);
  std::vector<Eigen::Vector3d> face_normal(n_faces);
  double total = 0;
  for (std::size_t f = 0; f < n_faces; ++f) {
    const auto fi = static_cast<Eigen::Index>(f);
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(fi, 0)).transpose();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.triangles(fi, 1)).transpose();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.triangles(fi, 2)).transpose();
    const Eigen::Vector3d cr = (b - a).cross(c - a);
    const double area = 0.5 * cr.norm();
    face_normal[f] = area > 0 ? Eigen::Vector3d(cr.normalized()) : Eigen::Vector3d::UnitZ();
    total += area;
    cumulative[f] = total;
  }
  const std::size_t n = std::clamp(static_cast<std::size_t>(total / (spacing * spacing)), min_points, max_points);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::vector<Eigen::Vector3d> points(n), normals(n);
  std::vector<int> labels(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double r = u01(rng) * total;
    const auto f = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), r) - cumulative.begin());
    const auto fi = static_cast<Eigen::Index>(std::min(f, n_faces - 1));
    double s = u01(rng), t = u01(rng);
    if (s + t > 1) {
      s = 1 - s;
      t = 1 - t;
    }
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(fi, 0)).transpose();
    const Eigen::Vector3d b = mesh.vertices.row(mesh.triangles(fi, 1)).transpose();
    const Eigen::Vector3d c = mesh.vertices.row(mesh.triangles(fi, 2)).transpose();
    points[i] = a + s * (b - a) + t * (c - a);
    normals[i] = face_normal[static_cast<std::size_t>(fi)];
    labels[i] = mesh.face_parts[static_cast<std::size_t>(fi)];
  }
  return SurfacePoints(std::move(points), std::move(normals), std::move(labels));
}

}  // namespace unidiff
