#include "unidiff/sim/convex_decomposition.hpp"

#include <map>
#include <numeric>
#include <string>

#include <HACD/hacdHACD.h>

#include "unidiff/common/error.hpp"

namespace unidiff {

namespace {

/// Connected components of the triangles (sharing a vertex), as triangle index lists.
std::vector<std::vector<Eigen::Index>> connectedComponents(Eigen::Index n_vertices, const Eigen::MatrixX3i& triangles) {
  std::vector<Eigen::Index> parent(static_cast<std::size_t>(n_vertices));
  std::iota(parent.begin(), parent.end(), Eigen::Index{0});
  auto root = [&](Eigen::Index v) {
    while (parent[static_cast<std::size_t>(v)] != v) v = parent[static_cast<std::size_t>(v)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(v)])];
    return v;
  };
  for (Eigen::Index f = 0; f < triangles.rows(); ++f) {
    for (int k = 1; k < 3; ++k) parent[static_cast<std::size_t>(root(triangles(f, k)))] = root(triangles(f, 0));
  }
  std::map<Eigen::Index, std::vector<Eigen::Index>> by_root;
  for (Eigen::Index f = 0; f < triangles.rows(); ++f) by_root[root(triangles(f, 0))].push_back(f);
  std::vector<std::vector<Eigen::Index>> out;
  for (auto& [r, faces] : by_root) out.push_back(std::move(faces));
  return out;
}

/// HACD of one connected piece of the mesh (the triangles `faces`), appended to `pieces`.
void decomposeComponent(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles,
                        const std::vector<Eigen::Index>& faces, const ConvexDecompositionConfig& cfg,
                        const std::string& input, std::vector<ConvexPiece>& pieces) {
  // HACD wants the component's own, compact vertex list; it normalises
  // (scales and shifts) the points in place, so they are a copy anyway.
  std::map<Eigen::Index, long> local;
  std::vector<HACD::Vec3<HACD::Real>> points;
  std::vector<HACD::Vec3<long>> tris;
  tris.reserve(faces.size());
  auto index = [&](Eigen::Index v) {
    const auto [it, added] = local.emplace(v, static_cast<long>(points.size()));
    if (added) points.emplace_back(vertices(v, 0), vertices(v, 1), vertices(v, 2));
    return it->second;
  };
  for (const Eigen::Index f : faces) {
    const long a = index(triangles(f, 0)), b = index(triangles(f, 1)), c = index(triangles(f, 2));
    tris.emplace_back(a, b, c);
  }

  HACD::HACD hacd;
  hacd.SetPoints(points.data());
  hacd.SetNPoints(points.size());
  hacd.SetTriangles(tris.data());
  hacd.SetNTriangles(tris.size());
  hacd.SetNClusters(cfg.min_clusters);
  hacd.SetConcavity(cfg.concavity);
  hacd.SetScaleFactor(cfg.scale);
  hacd.SetCompacityWeight(cfg.compacity_weight);
  hacd.SetVolumeWeight(cfg.volume_weight);
  hacd.SetNVerticesPerCH(cfg.max_vertices_per_hull);
  hacd.SetAddExtraDistPoints(false);
  hacd.SetAddNeighboursDistPoints(false);
  hacd.SetAddFacesPoints(false);
  if (!hacd.Compute()) throw InputError(input, "convex decomposition (HACD) failed");

  for (std::size_t c = 0; c < hacd.GetNClusters(); ++c) {
    std::vector<HACD::Vec3<HACD::Real>> hull_points(hacd.GetNPointsCH(c));
    std::vector<HACD::Vec3<long>> hull_tris(hacd.GetNTrianglesCH(c));
    if (hull_points.size() < 4) continue;  // a flat sliver: no volume to collide with
    hacd.GetCH(c, hull_points.data(), hull_tris.data());
    ConvexPiece piece;
    piece.reserve(hull_points.size());
    for (const auto& p : hull_points) piece.emplace_back(p.X(), p.Y(), p.Z());
    pieces.push_back(std::move(piece));
  }
}

}  // namespace

std::vector<ConvexPiece> decomposeConvex(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles,
                                         const ConvexDecompositionConfig& cfg, const std::string& input) {
  if (triangles.rows() == 0) throw InputError(input, "empty mesh");
  // HACD needs a connected mesh: objects made of separate closed shells
  // (touching boxes, say) are decomposed one shell at a time.
  std::vector<ConvexPiece> pieces;
  for (const auto& faces : connectedComponents(vertices.rows(), triangles)) {
    decomposeComponent(vertices, triangles, faces, cfg, input, pieces);
  }
  if (pieces.empty()) throw InputError(input, "convex decomposition (HACD) gave no hull");
  return pieces;
}

}  // namespace unidiff
