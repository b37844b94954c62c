#pragma once
// Without an object mask: the object is the scene cluster that holds the part.
#include <optional>

#include <Eigen/Core>

#include "unidiff/grounding/grounding_config.hpp"
#include "unidiff/io/scene_cloud.hpp"

namespace unidiff {

struct Plane {
  Eigen::Vector3d normal;  ///< unit, pointing up (towards base +z)
  double offset = 0;       ///< plane: normal . p + offset = 0
  double signedDistance(const Eigen::Vector3d& p) const { return normal.dot(p) + offset; }
};

/// RANSAC (PCL SACSegmentation) for the largest plane within
/// cfg.plane_max_tilt_deg of horizontal; nullopt when none is found.
std::optional<Plane> fitTablePlane(const Cloud& scene_base, const GroundingConfig& cfg);

/// Points above `plane` by more than `distance` (m).
Cloud pointsAbove(const Cloud& cloud, const Plane& plane, double distance);

/// Euclidean clusters (PCL) of `scene_above`; returns the points of the
/// cluster that holds most of `part`'s points, plus any other cluster holding
/// at least a quarter as many. Empty when no part point is near a cluster.
Cloud clusterAroundPart(const Cloud& scene_above, const Cloud& part, const GroundingConfig& cfg);

}  // namespace unidiff
