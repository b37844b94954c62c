#pragma once
// A triangle mesh as the convex pieces Bullet collides with: Bullet's HACD
// (hierarchical approximate convex decomposition), computed on every run from
// the mesh (nothing cached on disk).
#include <vector>

#include <Eigen/Core>

#include "unidiff/sim/sim_config.hpp"

namespace unidiff {

/// One convex piece: the vertices of its hull (same frame as the mesh).
using ConvexPiece = std::vector<Eigen::Vector3d>;

/// Convex pieces of a closed triangle mesh, one connected component at a
/// time: the component's hull when it nearly fills it, HACD otherwise. Deterministic for a given mesh
/// and config. Throws InputError naming `input` when HACD gives no hull.
std::vector<ConvexPiece> decomposeConvex(const Eigen::MatrixX3d& vertices, const Eigen::MatrixX3i& triangles,
                                         const ConvexDecompositionConfig& cfg, const std::string& input);

}  // namespace unidiff
