#include "unidiff/robot/inverse_kinematics.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "kinematics_workspace.hpp"

namespace unidiff {

namespace {

using Clock = std::chrono::steady_clock;
using Residual = Eigen::Matrix<double, 6, 1>;
constexpr double kInf = std::numeric_limits<double>::infinity();
/// The CPU clock is read every this many cost evaluations (a read costs
/// about half an evaluation).
constexpr int kClockEvery = 8;

/// CPU time of the calling thread (ms).
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e3 + static_cast<double>(ts.tv_nsec) * 1e-6;
}

double elapsedMs(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// Everything the cost function needs; lives on solveIk's stack.
struct Problem {
  nlopt_opt opt = nullptr;
  const ArmKernel* kernel = nullptr;
  ArmJoints lower, upper;
  Eigen::Vector3d p_target;
  Eigen::Matrix3d R_target;
  double w = 0, w2 = 0;  ///< orientation weight (m/rad) and its square
  double tol_p = 0, tol_r = 0;
  double cpu_deadline_ms = 0;  ///< threadCpuMs() at which the budget is spent
  // Scratch.
  Isometry3 T = Isometry3::Identity();
  ArmJacobian J;
  ArmJoints grad;
  // Best point seen so far, over all attempts.
  double best_cost = kInf;
  ArmJoints best_q;
  double best_p = kInf, best_r = kInf;
  bool solved = false;
  bool out_of_time = false;
  int evaluations = 0;

  /// Reads the clock every kClockEvery evaluations; true once the budget is spent.
  bool timeUp() {
    if (!out_of_time && evaluations % kClockEvery == 0) out_of_time = threadCpuMs() >= cpu_deadline_ms;
    return out_of_time;
  }
};

struct PoseError {
  double cost = kInf;  ///< NLopt's cost (m^2)
  double pos = kInf;   ///< |e_p| (m)
  double rot = kInf;   ///< rotation angle (rad)
  Residual r;          ///< least-squares residual (e_p; w log(R R*^T)) (m)
};

/// Cost f = |e_p|^2 + w^2 (3 - tr M) with M = R R*^T (about |e_p|^2 +
/// w^2 theta^2), and its gradient: with dR = [dw]x R, d(tr M) = tr([dw]x M)
/// = dw . v, v = (M12 - M21, M20 - M02, M01 - M10), so
/// grad = 2 J_v^T e_p - w^2 J_w^T v.
PoseError evaluate(Problem& P, const ArmJoints& q, double* grad) {
  ++P.evaluations;
  evalArmKernel(*P.kernel, q, P.T, grad ? &P.J : nullptr);
  const Eigen::Vector3d e_p = P.T.translation() - P.p_target;
  const Eigen::Matrix3d M = P.T.linear() * P.R_target.transpose();
  const Eigen::Vector3d v(M(1, 2) - M(2, 1), M(2, 0) - M(0, 2), M(0, 1) - M(1, 0));
  const double tr = M.trace();
  const double sin_t = 0.5 * v.norm();
  PoseError e;
  e.cost = e_p.squaredNorm() + P.w2 * (3.0 - tr);
  e.pos = e_p.norm();
  e.rot = std::atan2(sin_t, 0.5 * (tr - 1.0));  // sin = |v|/2, cos = (tr - 1)/2
  // log(M) = theta * axis and vee(M - M^T) / 2 = -v / 2 = sin(theta) * axis.
  const double scale = sin_t > 1e-12 ? e.rot / sin_t : 1.0;
  e.r.head<3>() = e_p;
  e.r.tail<3>() = (-0.5 * scale * P.w) * v;
  if (grad) {
    Eigen::Map<ArmJoints> g(grad);
    g.noalias() = 2.0 * P.J.topRows<3>().transpose() * e_p;
    g.noalias() -= P.w2 * P.J.bottomRows<3>().transpose() * v;
  }
  return e;
}

void record(Problem& P, const ArmJoints& q, const PoseError& e) {
  const bool within = e.pos <= P.tol_p && e.rot <= P.tol_r;
  // A point within tolerance beats any that is not; otherwise the lower cost wins.
  if ((within && !P.solved) || (within == P.solved && e.cost < P.best_cost)) {
    P.best_cost = e.cost;
    P.best_q = q;
    P.best_p = e.pos;
    P.best_r = e.rot;
  }
  if (within) P.solved = true;
}

double costCallback(unsigned /*n = kArmJoints*/, const double* x, double* grad, void* data) {
  Problem& P = *static_cast<Problem*>(data);
  // Clamped in case the optimiser steps a hair outside a bound: the cost is
  // only evaluated, and a best point only recorded, within the limits.
  const ArmJoints q = Eigen::Map<const ArmJoints>(x).cwiseMax(P.lower).cwiseMin(P.upper);
  const PoseError e = evaluate(P, q, grad);
  if (!std::isfinite(e.cost)) return kInf;
  record(P, q, e);
  if (P.solved || P.timeUp()) nlopt_force_stop(P.opt);
  return e.cost;
}

/// Damped Gauss-Newton (Levenberg-Marquardt) on the residual (e_p; w log),
/// steps clamped into the limits and to 0.5 rad per joint. From a good start
/// it meets the tolerances in a handful of iterations; otherwise (a limit
/// active, a local minimum) it stops and returns the last accepted point
/// for NLopt to carry on from.
ArmJoints dampedNewton(Problem& P, const ArmJoints& start, int iterations) {
  ArmJoints q = start;
  PoseError e = evaluate(P, q, P.grad.data());
  record(P, q, e);
  Eigen::Matrix<double, 6, kArmJoints> Jr = P.J;
  Jr.bottomRows<3>() *= P.w;
  double lambda2 = 1e-4;  // damping^2 (m^2)
  for (int it = 0; it < iterations && !P.solved && !P.timeUp(); ++it) {
    Eigen::Matrix<double, 6, 6> A = Jr * Jr.transpose();
    A.diagonal().array() += lambda2;
    ArmJoints dq = -Jr.transpose() * A.ldlt().solve(e.r);
    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > 0.5) dq *= 0.5 / largest;
    const ArmJoints q_new = (q + dq).cwiseMax(P.lower).cwiseMin(P.upper);
    const PoseError e_new = evaluate(P, q_new, P.grad.data());
    if (!std::isfinite(e_new.cost)) break;
    record(P, q_new, e_new);
    if (e_new.r.squaredNorm() < e.r.squaredNorm()) {
      q = q_new;
      e = e_new;
      Jr = P.J;
      Jr.bottomRows<3>() *= P.w;
      lambda2 = std::max(0.25 * lambda2, 1e-8);
    } else {
      lambda2 *= 8.0;
      if (lambda2 > 1.0) break;  // no progress
    }
  }
  return q;
}

nlopt_opt optimiserFor(KinematicsWorkspace::Impl::ArmSolvers& s, const ArmJoints& lower, const ArmJoints& upper) {
  if (!s.opt) {
    s.opt = nlopt_create(NLOPT_LD_SLSQP, static_cast<unsigned>(kArmJoints));
    if (!s.opt) throw std::runtime_error("solveIk: NLopt could not create the SLSQP optimiser");
    nlopt_set_lower_bounds(s.opt, lower.data());
    nlopt_set_upper_bounds(s.opt, upper.data());
    // Success is decided by the tolerances (forced stop in the cost); these
    // only end attempts that have stalled.
    nlopt_set_xtol_abs1(s.opt, 1e-10);
    nlopt_set_ftol_abs(s.opt, 1e-16);
  }
  return s.opt;
}

void validate(const IkConfig& cfg) {
  auto need = [](bool ok, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("IkConfig: ") + what);
  };
  need(cfg.time_budget_ms > 0, "time_budget_ms must be > 0");
  need(cfg.max_restarts >= 0, "max_restarts must be >= 0");
  need(cfg.newton_iterations >= 0, "newton_iterations must be >= 0");
  need(cfg.max_evaluations_per_attempt > 0, "max_evaluations_per_attempt must be > 0");
  need(cfg.position_tolerance > 0, "position_tolerance must be > 0");
  need(cfg.orientation_tolerance > 0, "orientation_tolerance must be > 0");
  need(cfg.orientation_weight > 0 && std::isfinite(cfg.orientation_weight), "orientation_weight must be > 0");
}

}  // namespace

const char* ikStatusName(IkStatus status) {
  switch (status) {
    case IkStatus::Solved: return "solved";
    case IkStatus::NotConverged: return "not_converged";
    case IkStatus::InvalidInput: return "invalid_input";
  }
  return "unknown";
}

IkResult solveIk(const RobotModel& model, KinematicsWorkspace& ws, Arm arm, const Isometry3& T_base_target,
                 const IkConfig& cfg, const ArmJoints* q_seed) {
  const Clock::time_point start = Clock::now();
  validate(cfg);
  if (!ws.belongsTo(model)) throw std::invalid_argument("solveIk: KinematicsWorkspace made for another RobotModel");

  const ArmJoints& lower = model.lowerLimits(arm);
  const ArmJoints& upper = model.upperLimits(arm);
  const ArmJoints seed = q_seed ? *q_seed : model.neutral(arm);
  const Eigen::Matrix3d R_target = T_base_target.linear();
  IkResult result;
  if (!seed.allFinite() || !T_base_target.matrix().allFinite() || !R_target.isUnitary(1e-6) ||
      R_target.determinant() < 0) {
    result.status = IkStatus::InvalidInput;
    result.q = seed.allFinite() ? ArmJoints(seed.cwiseMax(lower).cwiseMin(upper)) : model.neutral(arm);
    result.position_error = result.orientation_error = kInf;
    result.time_ms = elapsedMs(start);
    return result;
  }

  KinematicsWorkspace::Impl::ArmSolvers& s = ws.impl().arm(arm);
  Problem P;
  P.opt = optimiserFor(s, lower, upper);
  P.kernel = &s.kernel;
  P.lower = lower;
  P.upper = upper;
  P.p_target = T_base_target.translation();
  P.R_target = R_target;
  P.w = cfg.orientation_weight;
  P.w2 = P.w * P.w;
  P.tol_p = cfg.position_tolerance;
  P.tol_r = cfg.orientation_tolerance;
  P.cpu_deadline_ms = threadCpuMs() + cfg.time_budget_ms;
  P.best_q = seed.cwiseMax(lower).cwiseMin(upper);

  nlopt_set_min_objective(P.opt, costCallback, &P);
  nlopt_set_maxeval(P.opt, cfg.max_evaluations_per_attempt);

  // Attempt 0 from the seed, then random restarts uniform within the limits
  // (one generator per solve: the same seed gives the same sequence).
  std::mt19937_64 rng(cfg.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  ArmJoints x = P.best_q;
  int restarts = 0;
  for (int attempt = 0; attempt <= cfg.max_restarts; ++attempt) {
    if (attempt > 0) {
      if (threadCpuMs() >= P.cpu_deadline_ms) break;
      restarts = attempt;
      for (int i = 0; i < kArmJoints; ++i) x[i] = lower[i] + unit(rng) * (upper[i] - lower[i]);
    }
    if (cfg.newton_iterations > 0) {
      x = dampedNewton(P, x, cfg.newton_iterations);
      if (P.solved) break;
      if (P.out_of_time) break;
    }
    nlopt_set_force_stop(P.opt, 0);
    double f = 0;
    nlopt_optimize(P.opt, x.data(), &f);  // the outcome is read from P (best point, solved)
    if (P.solved || P.out_of_time) break;
  }
  nlopt_set_min_objective(P.opt, costCallback, nullptr);  // no pointer to this stack frame survives

  result.status = P.solved ? IkStatus::Solved : IkStatus::NotConverged;
  result.q = P.best_q;
  result.position_error = P.best_p;
  result.orientation_error = P.best_r;
  result.restarts = restarts;
  result.evaluations = P.evaluations;
  result.time_ms = elapsedMs(start);
  return result;
}

double jointLimitMargin(const RobotModel& model, Arm arm, const ArmJoints& q) {
  if (!q.allFinite()) return 0.0;
  const ArmJoints& lo = model.lowerLimits(arm);
  const ArmJoints& hi = model.upperLimits(arm);
  const ArmJoints margin = (q - lo).cwiseMin(hi - q).cwiseQuotient(hi - lo);
  return std::clamp(margin.minCoeff(), 0.0, 0.5);
}

}  // namespace unidiff
