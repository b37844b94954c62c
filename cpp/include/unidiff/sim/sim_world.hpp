#pragma once
// The headless Bullet world everything is simulated in: a Featherstone
// multibody dynamics world stepped at a fixed time step on the calling thread
// (no threads, no wall clock), so that one input always gives one outcome.
#include <memory>
#include <utility>
#include <vector>

#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>

#include "unidiff/sim/sim_config.hpp"

class btDefaultCollisionConfiguration;
class btCollisionDispatcher;
class btBroadphaseInterface;
class btMultiBodyConstraintSolver;

namespace unidiff {

class SimWorld {
 public:
  explicit SimWorld(const SimConfig& cfg);
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  btMultiBodyDynamicsWorld& dynamics() { return *world_; }
  const SimConfig& config() const { return cfg_; }

  /// Advances the world by exactly one time step.
  void step();
  /// Simulated time (s) and steps since construction.
  double time() const { return static_cast<double>(steps_) * cfg_.time_step; }
  long steps() const { return steps_; }

  /// Contact points between `a` and `b` found by the last step whose
  /// separation is at most `max_distance` (m; negative = penetrating).
  int contactPoints(const btCollisionObject* a, const btCollisionObject* b, double max_distance) const;
  /// Every pair of collision objects with a contact point within `max_distance` (m) after the last step.
  std::vector<std::pair<const btCollisionObject*, const btCollisionObject*>> touchingPairs(double max_distance) const;

 private:
  SimConfig cfg_;
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config_;
  std::unique_ptr<btCollisionDispatcher> dispatcher_;
  std::unique_ptr<btBroadphaseInterface> broadphase_;
  std::unique_ptr<btMultiBodyConstraintSolver> solver_;
  std::unique_ptr<btMultiBodyDynamicsWorld> world_;
  long steps_ = 0;
};

}  // namespace unidiff
