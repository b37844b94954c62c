#include "unidiff/sim/sim_world.hpp"

#include <stdexcept>

#include <BulletCollision/BroadphaseCollision/btDbvtBroadphase.h>
#include <BulletCollision/CollisionDispatch/btCollisionDispatcher.h>
#include <BulletCollision/CollisionDispatch/btDefaultCollisionConfiguration.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>

#include "unidiff/sim/bullet_conversions.hpp"

namespace unidiff {

SimWorld::SimWorld(const SimConfig& cfg)
    : cfg_(cfg),
      collision_config_(std::make_unique<btDefaultCollisionConfiguration>()),
      dispatcher_(std::make_unique<btCollisionDispatcher>(collision_config_.get())),
      broadphase_(std::make_unique<btDbvtBroadphase>()),
      solver_(std::make_unique<btMultiBodyConstraintSolver>()),
      world_(std::make_unique<btMultiBodyDynamicsWorld>(dispatcher_.get(), broadphase_.get(), solver_.get(),
                                                        collision_config_.get())) {
  if (!(cfg.time_step > 0) || cfg.solver_iterations < 1) {
    throw std::invalid_argument("SimConfig: time_step and solver_iterations must be positive");
  }
  world_->setGravity(btVector3(0, 0, toBt(-cfg.gravity)));
  world_->getSolverInfo().m_numIterations = cfg.solver_iterations;
}

// The bodies added by others are removed by their owners, which the callers
// destroy before the world (see GraspSimulation).
SimWorld::~SimWorld() = default;

void SimWorld::step() {
  // maxSubSteps = 0: one step of exactly time_step, no interpolation.
  world_->stepSimulation(toBt(cfg_.time_step), 0, toBt(cfg_.time_step));
  ++steps_;
}

int SimWorld::contactPoints(const btCollisionObject* a, const btCollisionObject* b, double max_distance) const {
  int n = 0;
  const int manifolds = dispatcher_->getNumManifolds();
  for (int i = 0; i < manifolds; ++i) {
    const btPersistentManifold* m = dispatcher_->getManifoldByIndexInternal(i);
    const bool pair = (m->getBody0() == a && m->getBody1() == b) || (m->getBody0() == b && m->getBody1() == a);
    if (!pair) continue;
    for (int k = 0; k < m->getNumContacts(); ++k) {
      if (m->getContactPoint(k).getDistance() <= max_distance) ++n;
    }
  }
  return n;
}

std::vector<std::pair<const btCollisionObject*, const btCollisionObject*>> SimWorld::touchingPairs(
    double max_distance) const {
  std::vector<std::pair<const btCollisionObject*, const btCollisionObject*>> out;
  const int manifolds = dispatcher_->getNumManifolds();
  for (int i = 0; i < manifolds; ++i) {
    const btPersistentManifold* m = dispatcher_->getManifoldByIndexInternal(i);
    for (int k = 0; k < m->getNumContacts(); ++k) {
      if (m->getContactPoint(k).getDistance() <= max_distance) {
        out.emplace_back(m->getBody0(), m->getBody1());
        break;
      }
    }
  }
  return out;
}

}  // namespace unidiff
