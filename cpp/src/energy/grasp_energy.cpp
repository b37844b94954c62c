#include "unidiff/energy/grasp_energy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace unidiff {

/// Buffers of one thread, sized once for the model (and grown only when a
/// larger cloud arrives), so that evaluating a pose allocates nothing.
struct GraspEnergy::Workspace {
  Workspace(const EnergyWeights& w, long max_cols) {
    const long h1 = w.point1.W.rows(), c = w.point2.W.rows();
    D.resize(3, max_cols);
    s.resize(max_cols);
    wk.resize(max_cols);
    kernel_grad.resize(max_cols);
    query_of.resize(max_cols);
    A1.resize(h1, max_cols);
    sig1.resize(h1, max_cols);
    S1.resize(h1, max_cols);
    A2.resize(c, max_cols);
    sig2.resize(c, max_cols);
    Hh.resize(c, max_cols);
    dH.resize(c, max_cols);
    dS1.resize(h1, max_cols);
    dD.resize(3, max_cols);
    q.resize(3, w.query_points.cols());
    d_cut.resize(3, w.query_points.cols());
    rho.resize(w.query_points.cols());
    drho.resize(w.query_points.cols());
    begin.resize(w.query_points.cols() + 1);
    x0.resize(w.head.front().W.cols());
    for (const DenseLayer& l : w.head) {
      z.emplace_back(l.W.rows());
      sz.emplace_back(l.W.rows());
      x.emplace_back(l.W.rows());
      dz.emplace_back(l.W.rows());
    }
    dx0.resize(x0.size());
  }
  void reserveCloud(long n) {
    if (d2.size() < n) {
      d2.resize(n);
      cand.resize(n);
    }
  }

  Eigen::Matrix3Xf D, dD, q;
  Eigen::Matrix3Xf d_cut;        ///< per query: the (K+1)-th nearest point, grasp frame / r
  Eigen::ArrayXf rho, drho;      ///< per query: r^2 / r_i^2 (1 without a cut) and dE/drho
  Eigen::ArrayXf s, wk, kernel_grad, d2;
  std::vector<int> query_of, cand, begin;
  Eigen::MatrixXf A1, sig1, S1, A2, sig2, Hh, dH, dS1;
  Eigen::VectorXf x0, dx0;
  std::vector<Eigen::VectorXf> z, sz, x, dz;
  long columns = 0;  ///< neighbour columns processed (statistics)  // head: pre-activation, its sigmoid, output, gradient
};

GraspPose applyTangent(const GraspPose& H, const PoseTangent& phi) {
  GraspPose out;
  out.t = H.t + phi.head<3>();
  const Eigen::Vector3f w = phi.tail<3>();
  const float angle = w.norm();
  out.R = angle > 0.0f ? Eigen::Matrix3f(Eigen::AngleAxisf(angle, w / angle).toRotationMatrix() * H.R) : H.R;
  return out;
}

GraspEnergy::GraspEnergy(EnergyWeights weights) : w_(std::move(weights)) {
  if (w_.head.empty()) throw std::invalid_argument("GraspEnergy: the head has no hidden layer");
}
GraspEnergy::~GraspEnergy() = default;
GraspEnergy::GraspEnergy(GraspEnergy&&) noexcept = default;
GraspEnergy& GraspEnergy::operator=(GraspEnergy&&) noexcept = default;

long GraspEnergy::neighbourColumns() const {
  long n = 0;
  for (const auto& ws : workspaces_) n += ws->columns;
  return n;
}

GraspEnergy::Workspace& GraspEnergy::workspace(int thread, long cloud_points) const {
  Workspace& ws = *workspaces_[static_cast<std::size_t>(thread)];
  ws.reserveCloud(cloud_points);
  return ws;
}

void GraspEnergy::evaluate(const EnergyCloud& cloud, const std::vector<GraspPose>& poses, float k,
                           std::vector<float>& energies, std::vector<PoseTangent>* gradients) const {
  evaluate(cloud, poses, std::vector<float>(poses.size(), k), energies, gradients);
}

void GraspEnergy::evaluate(const EnergyCloud& cloud, const std::vector<GraspPose>& poses, const std::vector<float>& k,
                           std::vector<float>& energies, std::vector<PoseTangent>* gradients) const {
  if (k.size() != poses.size()) throw std::invalid_argument("GraspEnergy::evaluate: one noise level per pose");
  if (cloud.size() == 0) throw std::invalid_argument("GraspEnergy::evaluate: empty cloud");
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  const long max_cols = w_.query_points.cols() * w_.info.neighbours;
  while (static_cast<int>(workspaces_.size()) < threads) workspaces_.push_back(std::make_unique<Workspace>(w_, max_cols));
  for (auto& ws : workspaces_) ws->reserveCloud(cloud.size());
  energies.resize(poses.size());
  if (gradients) gradients->resize(poses.size());
  const long n = static_cast<long>(poses.size());
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long i = 0; i < n; ++i) {
    int thread = 0;
#ifdef _OPENMP
    thread = omp_get_thread_num();
#endif
    const std::size_t u = static_cast<std::size_t>(i);
    energies[u] = evaluateOne(cloud, poses[u], k[u], workspace(thread, cloud.size()), gradients ? &(*gradients)[u] : nullptr);
  }
}

namespace {

/// out = silu(a), sig = sigmoid(a), coefficient-wise over the first `cols` columns.
void silu(const Eigen::MatrixXf& a, Eigen::MatrixXf& sig, Eigen::MatrixXf& out, long cols) {
  sig.leftCols(cols).array() = 1.0f / (1.0f + (-a.leftCols(cols).array()).exp());
  out.leftCols(cols).array() = a.leftCols(cols).array() * sig.leftCols(cols).array();
}

Eigen::Vector3f cross(const Eigen::Vector3f& a, const Eigen::Vector3f& b) { return a.cross(b); }

}  // namespace

float GraspEnergy::evaluateOne(const EnergyCloud& cloud, const GraspPose& H, float k, Workspace& ws,
                               PoseTangent* grad) const {
  const EnergyModelInfo& info = w_.info;
  const Eigen::Matrix3Xf& P = cloud.points();
  const long N = P.cols();
  const long Q = w_.query_points.cols();
  const long K = info.neighbours;
  const long C = w_.point2.W.rows();
  const float r = info.radius, r2 = r * r;
  const float invK = 1.0f / static_cast<float>(K);

  // 1. Query points and their neighbours within the radius (the K nearest).
  ws.q.noalias() = H.R * w_.query_points;
  ws.q.colwise() += H.t;
  long M = 0;
  for (long i = 0; i < Q; ++i) {
    ws.begin[static_cast<std::size_t>(i)] = static_cast<int>(M);
    ws.d2.head(N) = (P.colwise() - ws.q.col(i)).colwise().squaredNorm().transpose().array();
    int nc = 0;
    for (long j = 0; j < N; ++j)
      if (ws.d2[j] < r2) ws.cand[static_cast<std::size_t>(nc++)] = static_cast<int>(j);
    ws.rho[i] = 1.0f;
    if (nc > K) {  // the kernel ends at the (K+1)-th nearest point
      std::nth_element(ws.cand.begin(), ws.cand.begin() + K, ws.cand.begin() + nc,
                       [&](int a, int b) { return ws.d2[a] < ws.d2[b]; });
      ws.d_cut.col(i) = H.R.transpose() * (P.col(ws.cand[static_cast<std::size_t>(K)]) - ws.q.col(i)) / r;
      ws.rho[i] = 1.0f / ws.d_cut.col(i).squaredNorm();
      nc = static_cast<int>(K);
    }
    for (int c = 0; c < nc; ++c) {
      const int j = ws.cand[static_cast<std::size_t>(c)];
      ws.D.col(M) = H.R.transpose() * (P.col(j) - ws.q.col(i)) / r;
      ws.query_of[static_cast<std::size_t>(M)] = static_cast<int>(i);
      ++M;
    }
  }
  ws.begin[static_cast<std::size_t>(Q)] = static_cast<int>(M);
  ws.columns += M;
  for (long m = 0; m < M; ++m) ws.s[m] = ws.D.col(m).squaredNorm() * ws.rho[ws.query_of[static_cast<std::size_t>(m)]];
  ws.wk.head(M) = (1.0f - ws.s.head(M)).max(0.0f).square();

  // 2. Shared point MLP on every neighbour, pooled per query.
  ws.A1.leftCols(M).noalias() = w_.point1.W * ws.D.leftCols(M);
  ws.A1.leftCols(M).colwise() += w_.point1.b;
  silu(ws.A1, ws.sig1, ws.S1, M);
  ws.A2.leftCols(M).noalias() = w_.point2.W * ws.S1.leftCols(M);
  ws.A2.leftCols(M).colwise() += w_.point2.b;
  silu(ws.A2, ws.sig2, ws.Hh, M);
  for (long i = 0; i < Q; ++i) {
    const long b = ws.begin[static_cast<std::size_t>(i)], e = ws.begin[static_cast<std::size_t>(i + 1)];
    auto f = ws.x0.segment(i * (C + 1), C);
    if (e > b) {
      f.noalias() = ws.Hh.middleCols(b, e - b) * ws.wk.segment(b, e - b).matrix();
      f *= invK;
      ws.x0[i * (C + 1) + C] = ws.wk.segment(b, e - b).sum() * invK;
    } else {
      f.setZero();
      ws.x0[i * (C + 1) + C] = 0.0f;
    }
  }
  const long F = info.time_frequencies;
  for (long m = 0; m < F; ++m) {
    const float a = k * static_cast<float>(M_PI * std::ldexp(1.0, static_cast<int>(m)));
    ws.x0[Q * (C + 1) + m] = std::sin(a);
    ws.x0[Q * (C + 1) + F + m] = std::cos(a);
  }

  // 3. Head.
  const std::size_t L = w_.head.size();
  for (std::size_t l = 0; l < L; ++l) {
    const Eigen::VectorXf& in = l == 0 ? ws.x0 : ws.x[l - 1];
    ws.z[l].noalias() = w_.head[l].W * in;
    ws.z[l] += w_.head[l].b;
    ws.sz[l].array() = 1.0f / (1.0f + (-ws.z[l].array()).exp());
    ws.x[l].array() = ws.z[l].array() * ws.sz[l].array();
  }
  float E = w_.out.W.row(0).dot(ws.x[L - 1]) + w_.out.b[0];

  // 4. Far-field term from the nearest point to the grasp centre.
  const Eigen::Vector3f c = H.R * w_.grasp_centre + H.t;
  long nearest = 0;
  ws.d2.head(N) = (P.colwise() - c).colwise().squaredNorm().transpose().array();
  ws.d2.head(N).minCoeff(&nearest);
  const Eigen::Vector3f to_c = c - P.col(nearest);
  const float dist = to_c.norm();
  const float sig = info.sigma(k);
  const float excess = std::max(0.0f, dist - info.far_radius);
  E += excess * excess / (2.0f * sig * sig);
  if (grad == nullptr) return E;

  // 5. Backward: head, pooling, point MLP, kernel weights, then the pose.
  ws.dz[L - 1] = w_.out.W.row(0).transpose();
  for (std::size_t l = L; l-- > 0;) {
    Eigen::VectorXf& dz = ws.dz[l];  // holds dE/dx_l on entry
    dz.array() *= ws.sz[l].array() * (1.0f + ws.z[l].array() * (1.0f - ws.sz[l].array()));
    if (l > 0) {
      ws.dz[l - 1].noalias() = w_.head[l].W.transpose() * dz;
    } else {
      ws.dx0.noalias() = w_.head[0].W.transpose() * dz;
    }
  }
  // w_m = (1 - s_m)^2 with s_m = |d_m|^2 rho_i: dw/dd_m = -4 (1 - s_m) rho_i d_m, dw/drho_i = -2 (1 - s_m) |d_m|^2.
  ws.drho.setZero();
  for (long m = 0; m < M; ++m) {
    const long i = ws.query_of[static_cast<std::size_t>(m)];
    const auto df = ws.dx0.segment(i * (C + 1), C);
    ws.dH.col(m) = (ws.wk[m] * invK) * df;
    const float dw = (df.dot(ws.Hh.col(m)) + ws.dx0[i * (C + 1) + C]) * invK;
    const float fall = std::max(0.0f, 1.0f - ws.s[m]);
    ws.kernel_grad[m] = dw * (-4.0f) * fall * ws.rho[i];
    ws.drho[i] += dw * (-2.0f) * fall * ws.s[m] / ws.rho[i];
  }
  ws.dH.leftCols(M).array() *= ws.sig2.leftCols(M).array() * (1.0f + ws.A2.leftCols(M).array() * (1.0f - ws.sig2.leftCols(M).array()));
  ws.dS1.leftCols(M).noalias() = w_.point2.W.transpose() * ws.dH.leftCols(M);
  ws.dS1.leftCols(M).array() *= ws.sig1.leftCols(M).array() * (1.0f + ws.A1.leftCols(M).array() * (1.0f - ws.sig1.leftCols(M).array()));
  ws.dD.leftCols(M).noalias() = w_.point1.W.transpose() * ws.dS1.leftCols(M);
  Eigen::Vector3f G = Eigen::Vector3f::Zero(), Omega = Eigen::Vector3f::Zero();
  for (long m = 0; m < M; ++m) {
    const Eigen::Vector3f g = ws.dD.col(m) + ws.kernel_grad[m] * ws.D.col(m);
    G += g;
    Omega += cross(g, ws.D.col(m) + w_.query_points.col(ws.query_of[static_cast<std::size_t>(m)]) / r);
  }
  for (long i = 0; i < Q; ++i) {  // the cut point: rho_i = 1 / |d_cut|^2
    if (ws.rho[i] == 1.0f || ws.drho[i] == 0.0f) continue;
    const Eigen::Vector3f g = (ws.drho[i] * -2.0f * ws.rho[i] * ws.rho[i]) * ws.d_cut.col(i);
    G += g;
    Omega += cross(g, ws.d_cut.col(i) + w_.query_points.col(i) / r);
  }
  // d_m = R^T (p - R g_i - t) / r under t + dt, exp(dw) R:
  //   dd/ddt = -R^T / r,  dd/ddw = R^T [p - t]x / r, and R^T (p - t) = r d_m + g_i.
  Eigen::Vector3f gt = -(H.R * G) / r;
  Eigen::Vector3f gw = H.R * Omega;
  if (excess > 0.0f) {
    const Eigen::Vector3f dc = (excess / (sig * sig)) * to_c / dist;
    gt += dc;
    gw += cross(H.R * w_.grasp_centre, dc);
  }
  grad->head<3>() = gt;
  grad->tail<3>() = gw;
  return E;
}

}  // namespace unidiff
