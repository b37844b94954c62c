#include "unidiff/sim/convex_decomposition.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <string>

#include <HACD/hacdHACD.h>
#include <LinearMath/btConvexHullComputer.h>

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

/// Volume enclosed by the closed triangles `faces` (divergence theorem).
double shellVolume(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles, const std::vector<Eigen::Index>& faces) {
  double six_v = 0;
  for (const Eigen::Index f : faces) {
    const Eigen::Vector3d a = vertices.row(triangles(f, 0)), b = vertices.row(triangles(f, 1)), c = vertices.row(triangles(f, 2));
    six_v += a.dot(b.cross(c));
  }
  return std::abs(six_v) / 6;
}

/// The convex hull of the shell's vertices: its volume and at most
/// `max_vertices` of its vertices, spread out by farthest-point sampling
/// (Bullet's hull support mapping visits every vertex).
std::pair<double, ConvexPiece> convexHull(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles,
                                          const std::vector<Eigen::Index>& faces, std::size_t max_vertices) {
  std::vector<double> coords;
  std::vector<bool> seen(static_cast<std::size_t>(vertices.rows()), false);
  for (const Eigen::Index f : faces) {
    for (int k = 0; k < 3; ++k) {
      const Eigen::Index v = triangles(f, k);
      if (seen[static_cast<std::size_t>(v)]) continue;
      seen[static_cast<std::size_t>(v)] = true;
      for (int i = 0; i < 3; ++i) coords.push_back(vertices(v, i));
    }
  }
  btConvexHullComputer hull;
  hull.compute(coords.data(), 3 * sizeof(double), static_cast<int>(coords.size() / 3), 0, 0);
  double six_v = 0;
  for (int f = 0; f < hull.faces.size(); ++f) {
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const btVector3& v0 = hull.vertices[first->getSourceVertex()];
    for (const btConvexHullComputer::Edge* e = first->getNextEdgeOfFace(); e->getTargetVertex() != first->getSourceVertex();
         e = e->getNextEdgeOfFace()) {
      six_v += static_cast<double>(v0.dot(hull.vertices[e->getSourceVertex()].cross(hull.vertices[e->getTargetVertex()])));
    }
  }
  std::vector<Eigen::Vector3d> all;
  for (int i = 0; i < hull.vertices.size(); ++i)
    all.emplace_back(static_cast<double>(hull.vertices[i].x()), static_cast<double>(hull.vertices[i].y()),
                     static_cast<double>(hull.vertices[i].z()));
  ConvexPiece kept;
  if (!all.empty()) {
    std::vector<double> d2(all.size(), std::numeric_limits<double>::max());
    std::size_t next = 0;
    while (kept.size() < std::min(max_vertices, all.size())) {
      kept.push_back(all[next]);
      double far = -1;
      for (std::size_t i = 0; i < all.size(); ++i) {
        d2[i] = std::min(d2[i], (all[i] - kept.back()).squaredNorm());
        if (d2[i] > far) far = d2[i], next = i;
      }
    }
  }
  return {std::abs(six_v) / 6, std::move(kept)};
}

}  // namespace

std::vector<ConvexPiece> decomposeConvex(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles,
                                         const ConvexDecompositionConfig& cfg, const std::string& input) {
  if (triangles.rows() == 0) throw InputError(input, "empty mesh");
  // HACD needs a connected mesh: objects made of separate closed shells
  // (touching boxes, say) are decomposed one shell at a time.
  std::vector<ConvexPiece> pieces;
  for (const auto& faces : connectedComponents(vertices.rows(), triangles)) {
    // A shell that nearly fills its hull (a bottle's body, a box) is its hull:
    // HACD would spend tens of seconds merging a smooth surface into the same.
    auto [hull_volume, hull] = convexHull(vertices, triangles, faces, cfg.max_vertices_per_hull);
    if (hull.size() >= 4 && shellVolume(vertices, triangles, faces) >= cfg.convex_shell_fill * hull_volume) {
      pieces.push_back(std::move(hull));
    } else {
      decomposeComponent(vertices, triangles, faces, cfg, input, pieces);
    }
  }
  if (pieces.empty()) throw InputError(input, "convex decomposition (HACD) gave no hull");
  return pieces;
}

}  // namespace unidiff
