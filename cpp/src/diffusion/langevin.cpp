#include "unidiff/diffusion/langevin.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

#include <Eigen/Geometry>

namespace unidiff {

namespace {

Eigen::Matrix3f randomRotation(std::mt19937_64& rng) {
  std::normal_distribution<float> n(0.0f, 1.0f);
  Eigen::Quaternionf q(n(rng), n(rng), n(rng), n(rng));  // uniform on SO(3) once normalised
  q.normalize();
  return q.toRotationMatrix();
}

void clip(PoseTangent& phi, float max_t, float max_w) {
  const float nt = phi.head<3>().norm(), nw = phi.tail<3>().norm();
  if (nt > max_t) phi.head<3>() *= max_t / nt;
  if (nw > max_w) phi.tail<3>() *= max_w / nw;
}

}  // namespace

LangevinSamples sampleLangevin(const GraspEnergy& energy, const EnergyCloud& object, const EnergyCloud* part,
                               const LangevinConfig& cfg, std::uint64_t seed,
                               const std::vector<const SamplingGuard*>& guards) {
  if (cfg.samples <= 0 || cfg.annealed_steps < 0 || cfg.refine_steps < 0) {
    throw std::invalid_argument("sampleLangevin: samples must be positive and step counts non-negative");
  }
  const EnergyCloud& target = part ? *part : object;
  if (target.size() == 0) throw std::invalid_argument("sampleLangevin: empty target cloud");
  std::mt19937_64 rng(seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_int_distribution<long> pick(0, target.size() - 1);
  const EnergyModelInfo& info = energy.info();
  const Eigen::Vector3f centre_in_grasp = energy.weights().grasp_centre;
  // The energy was trained with rotation noise lambda times the translation noise: the steps are preconditioned
  // by M = diag(1, 1, 1, lambda^2, lambda^2, lambda^2), so drift and noise on the rotation are lambda^2 and lambda
  // times those on the translation (the same stationary density exp(-E)). The guards' gradients are preconditioned
  // with the energy's: leaving them out let the lambda = 3 energy tried (README) turn grippers through the table
  // (27 of 48 samples clear in the flat-bar test of test_diffusion, against 38).
  const float lambda = info.rotation_scale;
  PoseTangent m_inverse = PoseTangent::Ones();
  m_inverse.tail<3>().setConstant(1.0f / (lambda * lambda));

  LangevinSamples out;
  const std::size_t n = static_cast<std::size_t>(cfg.samples);
  out.poses.resize(n);
  for (GraspPose& H : out.poses) {
    H.R = randomRotation(rng);
    const Eigen::Vector3f offset(normal(rng), normal(rng), normal(rng));
    H.t = target.points().col(pick(rng)) + cfg.init_spread * offset - H.R * centre_in_grasp;
  }

  EnergyCloud part_cloud;
  if (part) {
    part_cloud = *part;
    if (cfg.part_far_radius > 0.0f) part_cloud.setFarRadius(cfg.part_far_radius);
    part = &part_cloud;
  }
  std::vector<float> e_obj, e_part;
  std::vector<PoseTangent> g_obj, g_part, g_guard(n);
  std::vector<PoseHessian> h_guard(n);
  auto step = [&](float k, float c, float noise) {
    energy.evaluate(object, out.poses, k, e_obj, &g_obj);
    out.evaluations += cfg.samples;
    if (part) {
      energy.evaluate(*part, out.poses, k, e_part, &g_part);
      out.evaluations += cfg.samples;
    }
    const float sq = std::sqrt(c) * noise;
    std::vector<const SamplingGuard*> active;
    for (const SamplingGuard* guard : guards)
      if (guard && guard->activeAt(k)) active.push_back(guard);
    // The guards' gradients in parallel (no random draws there), the updates in order.
#pragma omp parallel for schedule(static)
    for (long i = 0; i < static_cast<long>(n); ++i) {
      PoseTangent& sum = g_guard[static_cast<std::size_t>(i)];
      PoseHessian& curvature = h_guard[static_cast<std::size_t>(i)];
      sum.setZero();
      curvature.setZero();
      PoseTangent g;
      PoseHessian h;
      for (const SamplingGuard* guard : active) {
        guard->evaluate(out.poses[static_cast<std::size_t>(i)], &g, &h);
        sum += g;
        curvature += h;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      const PoseTangent& g = (part && e_part[i] > e_obj[i]) ? g_part[i] : g_obj[i];
      // The drift -(c/2) M dE/dphi, with the Gauss-Newton curvature B of the guards that give one (the table's)
      // taken implicitly where a gripper is in them: -((2/c) M^-1 + B)^-1 dE/dphi. An explicit step on a barrier
      // of stiffness w overshoots once (c/2) w (points inside) > 2, which the table's barrier at w = 400 passed
      // at every noise level (at k = 0, c/2 w = 0.8 per point): grippers bounced through the table instead of
      // resting on it.
      PoseTangent phi;
      if (h_guard[i].isZero()) {
        phi = -0.5f * c * (g + g_guard[i]);
        phi.tail<3>() *= lambda * lambda;
      } else {
        PoseHessian A = h_guard[i];
        A.diagonal() += (2.0f / c) * m_inverse;
        phi = -A.ldlt().solve(g + g_guard[i]);
      }
      if (sq > 0.0f)
        for (int a = 0; a < 6; ++a) phi[a] += (a < 3 ? sq : lambda * sq) * normal(rng);
      clip(phi, cfg.max_translation, cfg.max_rotation);
      out.poses[i] = applyTangent(out.poses[i], phi);
    }
  };
  for (int s = 0; s < cfg.annealed_steps; ++s) {
    const float k = cfg.annealed_steps > 1
                        ? cfg.k_start * (1.0f - static_cast<float>(s) / static_cast<float>(cfg.annealed_steps - 1))
                        : 0.0f;
    const float sigma = info.sigma(k);
    step(k, cfg.step * sigma * sigma, cfg.noise);
  }
  const float s0 = info.sigma(0.0f);
  for (int s = 0; s < cfg.refine_steps; ++s) step(0.0f, cfg.refine_step * s0 * s0, 0.0f);

  energy.evaluate(object, out.poses, 0.0f, out.energy_object, nullptr);
  if (part) energy.evaluate(*part, out.poses, 0.0f, out.energy_part, nullptr);
  return out;
}

}  // namespace unidiff
