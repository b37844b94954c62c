#include "unidiff/collision/collision_config.hpp"

#include <cmath>

#include "unidiff/common/error.hpp"

namespace unidiff {

void CollisionConfig::validate() const {
  if (!(std::isfinite(point_radius) && point_radius >= 0))
    throw InputError("CollisionConfig.point_radius", "must be a finite length >= 0 m");
  if (allowed_points < 0) throw InputError("CollisionConfig.allowed_points", "must be >= 0");
  if (!(std::isfinite(dual_clearance) && dual_clearance >= 0))
    throw InputError("CollisionConfig.dual_clearance", "must be a finite length >= 0 m");
  if (!(std::isfinite(approach_step) && approach_step >= 0))
    throw InputError("CollisionConfig.approach_step", "must be a finite length >= 0 m");
}

}  // namespace unidiff
