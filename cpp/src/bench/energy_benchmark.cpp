#include "unidiff/bench/energy_benchmark.hpp"

#include <chrono>
#include <cmath>
#include <optional>

#include <Eigen/Core>

#include "unidiff/common/error.hpp"
#include "unidiff/dataset/npy.hpp"
#include "unidiff/energy/energy_cloud.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/robot/gripper.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace unidiff {

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

Eigen::Matrix3Xf readPoints(const std::filesystem::path& file) {
  std::vector<std::size_t> shape;
  const std::vector<double> v = readNpyFloats(file, shape);
  if (shape.size() != 2 || shape[1] != 3 || shape[0] == 0) throw InputError(file.string(), "expected an N x 3 array of points");
  Eigen::Matrix3Xf m(3, static_cast<long>(shape[0]));
  for (std::size_t i = 0; i < shape[0]; ++i)
    for (int a = 0; a < 3; ++a) m(a, static_cast<long>(i)) = static_cast<float>(v[3 * i + static_cast<std::size_t>(a)]);
  if (!m.allFinite()) throw InputError(file.string(), "points contain NaN or infinity");
  return m;
}

Cloud toCloud(const Eigen::Matrix3Xf& m) {
  Cloud c;
  for (long i = 0; i < m.cols(); ++i) c.push_back(pcl::PointXYZ(m(0, i), m(1, i), m(2, i)));
  return c;
}

GraspEnergy loadEnergy(const std::filesystem::path& weights) {
  return GraspEnergy(loadEnergyWeights(weights.empty() ? defaultEnergyWeightsPath() : weights, GripperModel::loadDefault().name()));
}

/// Achieved fp32 GEMM rate of Eigen on this machine (GFLOP/s), square matrices of size n.
double gemmRate(int n) {
  Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n), c(n, n);
  c.noalias() = a * b;  // warm up
  double best = 0;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = Clock::now();
    c.noalias() = a * b;
    best = std::max(best, 2.0 * n * n * n / seconds(t0, Clock::now()) * 1e-9);
  }
  volatile float keep = c(0, 0);  // the product is used, so it is not optimised away
  (void)keep;
  return best;
}

}  // namespace

int runEnergyBenchmark(const EnergyBenchmarkOptions& o, std::ostream& out) {
#ifdef _OPENMP
  omp_set_num_threads(o.threads);
#endif
  Eigen::setNbThreads(o.threads);
  const GraspEnergy energy = loadEnergy(o.weights);
  const EnergyCloud cloud(readPoints(o.cloud));
  std::vector<std::size_t> shape;
  const std::vector<double> T = readNpyFloats(o.poses, shape);
  if (shape.size() != 3 || shape[1] != 4 || shape[2] != 4 || shape[0] == 0) throw InputError(o.poses.string(), "expected B x 4 x 4 poses");
  std::vector<GraspPose> poses(shape[0]);
  for (std::size_t i = 0; i < shape[0]; ++i) {
    for (int r = 0; r < 3; ++r) {
      poses[i].t[r] = static_cast<float>(T[16 * i + static_cast<std::size_t>(4 * r + 3)]);
      for (int c = 0; c < 3; ++c) poses[i].R(r, c) = static_cast<float>(T[16 * i + static_cast<std::size_t>(4 * r + c)]);
    }
  }
  std::vector<float> e;
  std::vector<PoseTangent> g;
  energy.evaluate(cloud, poses, o.k, e, &g);  // warm up
  const long cols0 = energy.neighbourColumns();
  const auto t0 = Clock::now();
  for (int r = 0; r < o.repeats; ++r) energy.evaluate(cloud, poses, o.k, e, &g);
  const double dt = seconds(t0, Clock::now());
  const double evals = static_cast<double>(o.repeats) * static_cast<double>(poses.size());
  const double cols_per_pose = static_cast<double>(energy.neighbourColumns() - cols0) / evals;
  // Multiply-adds of the forward pass and of the backward pass to the inputs (2 flops each).
  const EnergyWeights& w = energy.weights();
  const double h1 = static_cast<double>(w.point1.W.rows()), c = static_cast<double>(w.point2.W.rows());
  double head = 0;
  for (const DenseLayer& l : w.head) head += static_cast<double>(l.W.size());
  head += static_cast<double>(w.out.W.size());
  const double flops = 2.0 * 2.0 * (cols_per_pose * (3.0 * h1 + h1 * c + c) + head);
  const double poses_per_s = evals / dt;
  const double gemm = gemmRate(1024);
  const Json j = {{"poses_per_s", poses_per_s},           {"batch", poses.size()},
                  {"threads", o.threads},                 {"cloud_points", cloud.size()},
                  {"neighbours_per_pose", cols_per_pose}, {"flops_per_pose", flops},
                  {"gflops", poses_per_s * flops * 1e-9}, {"gemm_gflops", gemm},
                  {"gemm_share", poses_per_s * flops * 1e-9 / gemm}};
  out << j.dump() << '\n';
  return 0;
}

int runSampleTool(const SampleToolOptions& o, std::ostream& out) {
  const GraspEnergy energy = loadEnergy(o.weights);
  const Cloud P = toCloud(readPoints(o.cloud));
  const Normalisation norm = Normalisation::fromObject(P, energy.info().scale_m);
  const EnergyCloud object = EnergyCloud::prepare(P, norm, energy.info());
  EnergyCloud part;
  if (!o.part.empty()) part = EnergyCloud::prepare(toCloud(readPoints(o.part)), norm, energy.info());
  if (!o.part.empty() && part.size() == 0) throw InputError(o.part.string(), "the part cloud is empty");
  std::optional<CollisionGuard> guard;
  if (o.collision_guard) {
    std::vector<Eigen::Vector3d> points;
    for (const auto& p : P.points) points.emplace_back(p.x, p.y, p.z);
    guard.emplace(points, GripperModel::loadDefault(), norm, o.langevin.collision);
  }
  const auto t0 = Clock::now();
  const LangevinSamples s = sampleLangevin(energy, object, o.part.empty() ? nullptr : &part, o.langevin, o.seed,
                                           {guard ? &*guard : nullptr});
  const double dt = seconds(t0, Clock::now());
  std::vector<float> T(16 * s.poses.size(), 0.0f);
  for (std::size_t i = 0; i < s.poses.size(); ++i) {
    const Eigen::Vector3d t = norm.toMetres(s.poses[i].t);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) T[16 * i + static_cast<std::size_t>(4 * r + c)] = s.poses[i].R(r, c);
      T[16 * i + static_cast<std::size_t>(4 * r + 3)] = static_cast<float>(t[r]);
    }
    T[16 * i + 15] = 1.0f;
  }
  writeNpyFloat32(o.out, T, {s.poses.size(), 4, 4});
  writeNpyFloat32(o.out.string() + ".energy.npy", s.energy_object, {s.poses.size()});
  out << "sampled " << s.poses.size() << " grasps (" << (o.part.empty() ? "unconstrained" : "part-guided")
      << (guard ? ", collision barrier" : "") << ", "
      << s.evaluations << " pose evaluations) in " << dt * 1e3 << " ms -> " << o.out.string() << '\n';
  return 0;
}

}  // namespace unidiff
