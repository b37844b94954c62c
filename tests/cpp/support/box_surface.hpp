#pragma once
// A box's surface as SurfacePoints, for hand-made contact and force-closure cases.
#include <Eigen/Core>

#include "unidiff/selection/surface_points.hpp"

namespace unidiff::test {

/// Points `step` apart on the faces of the axis-aligned box [lo, hi], each
/// with its face's normal, outward (`normal_sign` +1) or inward (-1, as a
/// sign-ambiguous estimate may give), all labelled `label`.
SurfacePoints boxSurface(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double step, int label = 0,
                         double normal_sign = 1.0);

}  // namespace unidiff::test
