#pragma once
// Annealed Langevin dynamics on SE(3) over the grasp energy: random initial
// poses around the target cloud, `annealed_steps` steps with the noise level k
// falling from k_start to 0, then `refine_steps` noise-free steps at k = 0; every
// update phi = -(c/2) M dE/dphi + sqrt(c) * noise * M^(1/2) z is applied as
// t <- t + dt, R <- exp(dw) R, with M = diag(1, 1, 1, l^2, l^2, l^2) and l the
// energy's rotation_scale (the ratio of rotation to translation noise in
// training). Unconstrained: the energy on P. Part-guided: each sample follows
// the gradient of the larger of E(H,k,P) and E(H,k,Pt).
// Every step also follows the gradient of the guards active at its noise
// level: barriers that keep the gripper above the plane the object rests on
// (support_plane.hpp) and off the points it would hit (collision_guard.hpp);
// where a guard gives its Gauss-Newton curvature B (the plane's), the drift
// is -((2/c) M^-1 + B)^-1 times the gradient, stable at any stiffness.
// Batched over all samples at once (the energy splits them over the cores);
// the random draws are serial, so a seed gives the same samples on any
// thread count.
#include <cstdint>
#include <vector>

#include "unidiff/diffusion/collision_guard.hpp"
#include "unidiff/diffusion/support_plane.hpp"
#include "unidiff/energy/grasp_energy.hpp"

namespace unidiff {

struct LangevinConfig {
  int samples = 128;          ///< N poses sampled together
  int annealed_steps = 40;    ///< T steps with k from k_start down to 0
  float k_start = 1.0f;       ///< noise level of the first annealed step (1: object size, any rotation)
  int refine_steps = 20;      ///< noise-free steps at k = 0
  // The learned landscape is flatter than the ideal score z / sigma, so the
  // steps are larger and the noise smaller than Langevin theory would set
  // (CGDF: c about 0.5 sigma^2, noise 0.5). Chosen on held-out objects:
  // with these, sampled energies reach those of labelled positives
  // (python -m energy_export.evaluate, see README).
  float step = 10.0f;         ///< c = step * sigma(k)^2 in the annealed phase
  float refine_step = 5.0f;   ///< c = refine_step * sigma(0)^2 in the refinement
  float noise = 0.1f;         ///< scale of the injected noise
  float part_far_radius = 0.15f;  ///< far-field r0 on the part cloud (normalised units; 0 = the model's)
  float init_spread = 0.3f;   ///< std of the initial grasp-centre offset from a cloud point (normalised units)
  float max_translation = 0.3f;  ///< clip of one translation step (normalised units)
  float max_rotation = 0.5f;     ///< clip of one rotation step (rad)
  SupportPlaneConfig support;    ///< the barrier above the plane the object rests on, where one is known
  CollisionGuardConfig collision;  ///< the barrier off the scene points and the camera's shadow
};

struct LangevinSamples {
  std::vector<GraspPose> poses;        ///< normalised frame
  std::vector<float> energy_object;    ///< E(H, 0, P)
  std::vector<float> energy_part;      ///< E(H, 0, Pt) (part-guided only)
  long evaluations = 0;                ///< energy+gradient evaluations of single poses
};

/// Samples cfg.samples grasps. `part` null: unconstrained on `object`; else
/// part-guided. `guards`: the barriers to add (none by default; cfg.support
/// and cfg.collision are for whoever builds them).
LangevinSamples sampleLangevin(const GraspEnergy& energy, const EnergyCloud& object, const EnergyCloud* part,
                               const LangevinConfig& cfg, std::uint64_t seed,
                               const std::vector<const SamplingGuard*>& guards = {});

}  // namespace unidiff
