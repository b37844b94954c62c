#pragma once
// A ground-truth object mesh with a part label per face, as the Python world
// writes it (gt/object_KK.ply + gt/object_KK_parts.npy), and area-weighted
// samples of its surface.
#include <cstdint>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "unidiff/selection/surface_points.hpp"

namespace unidiff {

struct LabelledMesh {
  Eigen::MatrixX3d vertices;   ///< m
  Eigen::MatrixX3i triangles;  ///< vertex indices, counter-clockwise seen from outside
  std::vector<int> face_parts; ///< part index per triangle

  /// Loads the PLY with PCL and the per-face labels; throws InputError naming the file.
  static LabelledMesh load(const std::filesystem::path& mesh_ply, const std::filesystem::path& parts_npy);
};

/// `spacing` (m) apart on average, at least `min_points`, at most `max_points`;
/// normals are the faces' outward normals. Seeded.
SurfacePoints sampleSurface(const LabelledMesh& mesh, double spacing, std::size_t min_points, std::size_t max_points,
                            std::uint64_t seed);

}  // namespace unidiff
