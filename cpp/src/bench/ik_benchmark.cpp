#include "unidiff/bench/ik_benchmark.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "unidiff/robot/inverse_kinematics.hpp"
#include "unidiff/robot/kinematics.hpp"
#include "unidiff/robot/robot_model.hpp"

namespace unidiff {

namespace {

const Arm kArms[] = {Arm::Left, Arm::Right};

/// The benchmark's success criterion (the planner's): solved, < 1 mm, < 0.01 rad.
bool success(const IkResult& r) { return r.solved() && r.position_error < 1e-3 && r.orientation_error < 0.01; }

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(p * static_cast<double>(v.size())));
  return v[i];
}

std::string format(const char* fmt, double a, double b = 0, double c = 0, double d = 0, double e = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d, e);
  return buf;
}

struct Stats {
  int n = 0, ok = 0;
  double restarts = 0;
  std::vector<double> times_ms;
  void add(const IkResult& r) {
    ++n;
    ok += success(r) ? 1 : 0;
    restarts += r.restarts;
    times_ms.push_back(r.time_ms);
  }
  std::string line() const {
    return format("%6.0f  %7.2f%%  %9.3f  %9.3f  %9.2f", n, 100.0 * ok / std::max(n, 1), quantile(times_ms, 0.5),
                  quantile(times_ms, 0.95), restarts / std::max(n, 1));
  }
};

/// Top-down grasp: approach (+z of the grasp frame) along -z of the base,
/// fingers' closing axis (y) at `yaw` (rad) about the vertical.
Isometry3 topDown(const Eigen::Vector3d& p, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = Eigen::Vector3d(c, s, 0);
  T.linear().col(1) = Eigen::Vector3d(s, -c, 0);
  T.linear().col(2) = Eigen::Vector3d(0, 0, -1);
  T.translation() = p;
  return T;
}

}  // namespace

int runIkBenchmark(int n, std::uint64_t seed, std::ostream& out) {
  if (n < 1) throw std::invalid_argument("runIkBenchmark: n must be >= 1");
  const RobotModel model = RobotModel::loadDefault();
  KinematicsWorkspace ws(model);
  IkConfig cfg;
  cfg.seed = seed;

  out << "IK benchmark: " << model.path().string() << "\n"
      << format("config: time budget %.1f ms, max restarts %.0f, %.0f evaluations per attempt, ", cfg.time_budget_ms,
                cfg.max_restarts, cfg.max_evaluations_per_attempt)
      << format("tolerance %.1e m / %.1e rad; success = solved, < 1 mm and < 0.01 rad; ", cfg.position_tolerance,
                cfg.orientation_tolerance)
      << std::thread::hardware_concurrency() << " hardware threads (one used)\n\n";

  // ---- random reachable poses ----------------------------------------------
  out << "random reachable poses (FK of uniform joints), seeded from the neutral pose\n"
      << "arm         n  success  median ms     p95 ms  restarts\n";
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Stats all;
  for (Arm arm : kArms) {
    Stats st;
    for (int k = 0; k < n; ++k) {
      ArmJoints q;
      for (int i = 0; i < kArmJoints; ++i)
        q[i] = model.lowerLimits(arm)[i] + unit(rng) * (model.upperLimits(arm)[i] - model.lowerLimits(arm)[i]);
      const IkResult r = solveIk(model, ws, arm, forwardKinematics(model, ws, arm, q), cfg);
      st.add(r);
      all.add(r);
    }
    char name[16];
    std::snprintf(name, sizeof name, "%-6s", armName(arm));
    out << name << st.line() << "\n";
  }
  out << "both  " << all.line() << "\n\n";

  // ---- table-top grid of top-down grasps ---------------------------------------
  const double x0 = 0.50, y0 = -0.35, z0 = -0.15, step = 0.05;
  const int nx = 8, ny = 15, nz = 5;
  const std::array<double, 4> yaws = {0.0, M_PI / 2, M_PI, -M_PI / 2};
  // reach[arm][iz][ix][iy] = number of yaws solved
  std::vector<int> reach(static_cast<std::size_t>(2 * nz * nx * ny), 0);
  auto cell = [&](int a, int iz, int ix, int iy) -> int& {
    return reach[static_cast<std::size_t>(((a * nz + iz) * nx + ix) * ny + iy)];
  };
  Stats grid_all, grid_ok;
  out << "table-top grid: top-down grasps (approach -z), x 0.50..0.85, y -0.35..0.35, z -0.15..0.05 m, step 0.05,"
         " yaw 0/90/180/270 deg\n"
      << "arm    z (m)   poses  success  positions reached (any yaw)  (all 4 yaws)\n";
  for (int a = 0; a < 2; ++a) {
    const Arm arm = kArms[a];
    for (int iz = 0; iz < nz; ++iz) {
      Stats st;
      int any = 0, every = 0;
      for (int ix = 0; ix < nx; ++ix) {
        for (int iy = 0; iy < ny; ++iy) {
          const Eigen::Vector3d p(x0 + step * ix, y0 + step * iy, z0 + step * iz);
          for (double yaw : yaws) {
            const IkResult r = solveIk(model, ws, arm, topDown(p, yaw), cfg);
            st.add(r);
            grid_all.add(r);
            if (success(r)) {
              grid_ok.add(r);
              ++cell(a, iz, ix, iy);
            }
          }
          any += cell(a, iz, ix, iy) > 0 ? 1 : 0;
          every += cell(a, iz, ix, iy) == static_cast<int>(yaws.size()) ? 1 : 0;
        }
      }
      char name[16];
      std::snprintf(name, sizeof name, "%-6s", armName(arm));
      out << name << format(" %6.2f  %6.0f  %6.1f%%  %15.1f%%  %21.1f%%", z0 + step * iz, st.n,
                            100.0 * st.ok / st.n, 100.0 * any / (nx * ny), 100.0 * every / (nx * ny))
          << "\n";
    }
  }
  out << "grid solve times, all   : " << format("median %.3f ms, p95 %.3f ms", quantile(grid_all.times_ms, 0.5),
                                               quantile(grid_all.times_ms, 0.95))
      << "\n"
      << "grid solve times, solved: " << format("median %.3f ms, p95 %.3f ms", quantile(grid_ok.times_ms, 0.5),
                                               quantile(grid_ok.times_ms, 0.95))
      << "\n"
      << format("grid success %.1f%% of %.0f solves\n\n", 100.0 * grid_all.ok / grid_all.n, grid_all.n);

  // Map: B both arms, L left only, R right only (some yaw), . neither.
  // Columns run from y = +0.35 (robot's left) to y = -0.35, rows from far x to near.
  out << "reachability map (some yaw): B both arms, L left only, R right only, . neither\n";
  for (int iz = 0; iz < nz; ++iz) {
    out << format("z = %.2f   y: +0.35 .. -0.35\n", z0 + step * iz);
    for (int ix = nx - 1; ix >= 0; --ix) {
      std::string row = format("  x %.2f  ", x0 + step * ix);
      for (int iy = ny - 1; iy >= 0; --iy) {
        const bool l = cell(0, iz, ix, iy) > 0, r = cell(1, iz, ix, iy) > 0;
        row += l && r ? 'B' : l ? 'L' : r ? 'R' : '.';
      }
      out << row << "\n";
    }
  }
  return 0;
}

}  // namespace unidiff
