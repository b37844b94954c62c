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
/// larger cloud arrives), so that evaluating poses allocates nothing.
struct GraspEnergy::Workspace {
  Workspace(const EnergyWeights& w, long columns_per_pose, long block)
      : max_cols(columns_per_pose), queries(w.query_points.cols()) {
    const long h1 = w.point1.W.rows(), c = w.point2.W.rows();
    D.resize(3, max_cols);
    dD.resize(3, max_cols);
    if (w.info.normal_neighbours > 0) {
      In.resize(w.info.pointInputs(), max_cols);
      dIn.resize(w.info.pointInputs(), max_cols);
      Mn.resize(3, max_cols);
    }
    s.resize(max_cols);
    wk.resize(max_cols);
    kernel_grad.resize(max_cols);
    A1.resize(h1, max_cols);
    sig1.resize(h1, max_cols);
    S1.resize(h1, max_cols);
    dS1.resize(h1, max_cols);
    A2.resize(c, max_cols);
    sig2.resize(c, max_cols);
    Hh.resize(c, max_cols);
    dH.resize(c, max_cols);
    q.resize(3, queries);
    d_cut.resize(3, queries);
    rho.resize(queries);
    drho.resize(queries);
    nb_point.resize(static_cast<std::size_t>(block * max_cols));
    nb_query.resize(static_cast<std::size_t>(block * max_cols));
    nb_count.resize(static_cast<std::size_t>(block));
    cut_point.resize(static_cast<std::size_t>(block * queries));
    nearest.resize(static_cast<std::size_t>(block));
    far.resize(block);
    X0.resize(w.head.front().W.cols(), block);
    dX0.resize(X0.rows(), block);
    for (const DenseLayer& l : w.head) {
      Z.emplace_back(l.W.rows(), block);
      SZ.emplace_back(l.W.rows(), block);
      X.emplace_back(l.W.rows(), block);
      dZ.emplace_back(l.W.rows(), block);
    }
  }
  void reserveCloud(long n) {
    if (d2.size() < n) {
      d2.resize(n);
      cand.resize(static_cast<std::size_t>(n));
      near.resize(static_cast<std::size_t>(n));
    }
  }

  long max_cols, queries;
  // One pose: neighbour offsets and the point MLP on them.
  Eigen::Matrix3Xf D, dD, q;
  Eigen::MatrixXf In, dIn;  ///< with normals: the point MLP's input [d; m m^T entries] and its gradient
  Eigen::Matrix3Xf Mn;      ///< with normals: each neighbour's normal in the grasp frame
  Eigen::Matrix3Xf d_cut;        ///< per query: the (K+1)-th nearest point, grasp frame / r
  Eigen::ArrayXf rho, drho;      ///< per query: r^2 / r_i^2 (1 without a cut) and dE/drho
  Eigen::ArrayXf s, wk, kernel_grad, d2;
  std::vector<int> cand;
  std::vector<int> near;  ///< one pose: the cloud points within reach of any query, ascending
  Eigen::MatrixXf A1, sig1, S1, dS1, A2, sig2, Hh, dH;
  // Each pose of a block: its neighbours (cloud index, query index), cut points, nearest point to the centre.
  std::vector<int> nb_point, nb_query, nb_count, cut_point, nearest;
  Eigen::ArrayXf far;  ///< far-field energy per pose
  // The head over a block: input, pre-activations, their sigmoids, outputs, gradients.
  Eigen::MatrixXf X0, dX0;
  std::vector<Eigen::MatrixXf> Z, SZ, X, dZ;
  long columns = 0;  ///< neighbour columns processed (statistics)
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
  if (w_.query_points.cols() > 0) {
    query_centre_ = w_.query_points.rowwise().mean();
    query_reach_ = (w_.query_points.colwise() - query_centre_).colwise().norm().maxCoeff() + w_.info.radius +
                   1e-3f;  // float rounding, and a rotation a little off orthonormal
  }
}
GraspEnergy::~GraspEnergy() = default;
GraspEnergy::GraspEnergy(GraspEnergy&&) noexcept = default;
GraspEnergy& GraspEnergy::operator=(GraspEnergy&&) noexcept = default;

long GraspEnergy::neighbourColumns() const {
  long n = 0;
  for (const auto& ws : workspaces_) n += ws->columns;
  return n;
}

void GraspEnergy::evaluate(const EnergyCloud& cloud, const std::vector<GraspPose>& poses, float k,
                           std::vector<float>& energies, std::vector<PoseTangent>* gradients) const {
  evaluate(cloud, poses, std::vector<float>(poses.size(), k), energies, gradients);
}

void GraspEnergy::evaluate(const EnergyCloud& cloud, const std::vector<GraspPose>& poses, const std::vector<float>& k,
                           std::vector<float>& energies, std::vector<PoseTangent>* gradients) const {
  if (k.size() != poses.size()) throw std::invalid_argument("GraspEnergy::evaluate: one noise level per pose");
  if (cloud.size() == 0) throw std::invalid_argument("GraspEnergy::evaluate: empty cloud");
  if (w_.info.normal_neighbours > 0 && !cloud.hasNormals()) {
    throw std::invalid_argument("GraspEnergy::evaluate: the model reads normals and the cloud has none");
  }
  int threads = 1;
#ifdef _OPENMP
  threads = omp_get_max_threads();
#endif
  const long max_cols = w_.query_points.cols() * w_.info.neighbours;
  while (static_cast<int>(workspaces_.size()) < threads) {
    workspaces_.push_back(std::make_unique<Workspace>(w_, max_cols, kBlock));
  }
  for (auto& ws : workspaces_) ws->reserveCloud(cloud.size());
  energies.resize(poses.size());
  if (gradients) gradients->resize(poses.size());
  const long n = static_cast<long>(poses.size());
  // As many blocks of at most kBlock poses as a multiple of the threads allows,
  // equally filled: 96 poses on 2 threads are 4 blocks of 24, not 32 + 32 + 32
  // with one thread idle for the third.
  const long rounds = std::max(1L, (n + threads * kBlock - 1) / (threads * kBlock));
  const long block = std::max(1L, (n + rounds * threads - 1) / (rounds * threads));
  const long blocks = (n + block - 1) / block;
#pragma omp parallel for schedule(static) num_threads(threads)
  for (long blk = 0; blk < blocks; ++blk) {
    int thread = 0;
#ifdef _OPENMP
    thread = omp_get_thread_num();
#endif
    const long first = blk * block, count = std::min(block, n - first);
    const std::size_t f = static_cast<std::size_t>(first);
    evaluateBlock(cloud, poses.data() + f, k.data() + f, count, *workspaces_[static_cast<std::size_t>(thread)],
                  energies.data() + f, gradients ? gradients->data() + f : nullptr);
  }
}

namespace {

/// out = silu(a), sig = sigmoid(a), coefficient-wise over the first `cols` columns.
void silu(const Eigen::MatrixXf& a, Eigen::MatrixXf& sig, Eigen::MatrixXf& out, long cols) {
  sig.leftCols(cols).array() = 1.0f / (1.0f + (-a.leftCols(cols).array()).exp());
  out.leftCols(cols).array() = a.leftCols(cols).array() * sig.leftCols(cols).array();
}

/// d = d * silu'(a) with sig = sigmoid(a), over the first `cols` columns.
void siluBackward(Eigen::MatrixXf& d, const Eigen::MatrixXf& a, const Eigen::MatrixXf& sig, long cols) {
  d.leftCols(cols).array() *= sig.leftCols(cols).array() * (1.0f + a.leftCols(cols).array() * (1.0f - sig.leftCols(cols).array()));
}

}  // namespace

void GraspEnergy::findNeighbours(const EnergyCloud& cloud, const GraspPose& H, Workspace& ws, long slot) const {
  const Eigen::Matrix3Xf& P = cloud.points();
  const long N = P.cols(), Q = ws.queries, K = w_.info.neighbours;
  const float r2 = w_.info.radius * w_.info.radius;
  ws.q.noalias() = H.R * w_.query_points;
  ws.q.colwise() += H.t;
  int* nb_point = ws.nb_point.data() + slot * ws.max_cols;
  int* nb_query = ws.nb_query.data() + slot * ws.max_cols;
  // Only the points within query_reach_ of the query points' centre can lie
  // within the radius of a query: one pass over the cloud finds them (in
  // ascending order, so the neighbours and their sums are those of a search
  // over the whole cloud), and each query searches those alone.
  const Eigen::Vector3f qc = H.R * query_centre_ + H.t;
  const float reach2 = query_reach_ * query_reach_;
  ws.d2.head(N) = (P.colwise() - qc).colwise().squaredNorm().transpose().array();
  long n_near = 0;
  for (long j = 0; j < N; ++j)
    if (ws.d2[j] <= reach2) ws.near[static_cast<std::size_t>(n_near++)] = static_cast<int>(j);
  int M = 0;
  for (long i = 0; i < Q; ++i) {
    const Eigen::Vector3f qi = ws.q.col(i);
    int nc = 0;
    for (long u = 0; u < n_near; ++u) {
      const int j = ws.near[static_cast<std::size_t>(u)];
      ws.d2[j] = (P.col(j) - qi).squaredNorm();
      if (ws.d2[j] < r2) ws.cand[static_cast<std::size_t>(nc++)] = j;
    }
    int& cut = ws.cut_point[static_cast<std::size_t>(slot * Q + i)];
    cut = -1;
    if (nc > K) {  // the kernel ends at the (K+1)-th nearest point
      std::nth_element(ws.cand.begin(), ws.cand.begin() + K, ws.cand.begin() + nc,
                       [&](int a, int b) { return ws.d2[a] < ws.d2[b]; });
      cut = ws.cand[static_cast<std::size_t>(K)];
      nc = static_cast<int>(K);
    }
    for (int c = 0; c < nc; ++c) {
      nb_point[M] = ws.cand[static_cast<std::size_t>(c)];
      nb_query[M] = static_cast<int>(i);
      ++M;
    }
  }
  ws.nb_count[static_cast<std::size_t>(slot)] = M;
  ws.columns += M;
  const Eigen::Vector3f c = centre(H);
  long nearest = 0;
  ws.d2.head(N) = (P.colwise() - c).colwise().squaredNorm().transpose().array();
  ws.d2.head(N).minCoeff(&nearest);
  ws.nearest[static_cast<std::size_t>(slot)] = static_cast<int>(nearest);
}

long GraspEnergy::pointFeatures(const EnergyCloud& cloud, const GraspPose& H, Workspace& ws, long slot) const {
  const Eigen::Matrix3Xf& P = cloud.points();
  const long Q = ws.queries;
  const float r = w_.info.radius;
  const long M = ws.nb_count[static_cast<std::size_t>(slot)];
  const int* nb_point = ws.nb_point.data() + slot * ws.max_cols;
  const int* nb_query = ws.nb_query.data() + slot * ws.max_cols;
  ws.q.noalias() = H.R * w_.query_points;
  ws.q.colwise() += H.t;
  for (long i = 0; i < Q; ++i) {
    const int cut = ws.cut_point[static_cast<std::size_t>(slot * Q + i)];
    ws.rho[i] = 1.0f;
    if (cut >= 0) {
      ws.d_cut.col(i) = H.R.transpose() * (P.col(cut) - ws.q.col(i)) / r;
      ws.rho[i] = 1.0f / ws.d_cut.col(i).squaredNorm();
    }
  }
  for (long m = 0; m < M; ++m) {
    ws.D.col(m) = H.R.transpose() * (P.col(nb_point[m]) - ws.q.col(nb_query[m])) / r;
    ws.s[m] = ws.D.col(m).squaredNorm() * ws.rho[nb_query[m]];
  }
  ws.wk.head(M) = (1.0f - ws.s.head(M)).max(0.0f).square();
  if (w_.info.normal_neighbours > 0) {
    const Eigen::Matrix3Xf& N = cloud.normals();
    for (long m = 0; m < M; ++m) {
      const Eigen::Vector3f n = H.R.transpose() * N.col(nb_point[m]);
      ws.Mn.col(m) = n;
      auto in = ws.In.col(m);
      in.head<3>() = ws.D.col(m);
      in.tail<6>() << n.x() * n.x(), n.y() * n.y(), n.z() * n.z(), n.x() * n.y(), n.x() * n.z(), n.y() * n.z();
    }
    ws.A1.leftCols(M).noalias() = w_.point1.W * ws.In.leftCols(M);
  } else {
    ws.A1.leftCols(M).noalias() = w_.point1.W * ws.D.leftCols(M);
  }
  ws.A1.leftCols(M).colwise() += w_.point1.b;
  silu(ws.A1, ws.sig1, ws.S1, M);
  ws.A2.leftCols(M).noalias() = w_.point2.W * ws.S1.leftCols(M);
  ws.A2.leftCols(M).colwise() += w_.point2.b;
  silu(ws.A2, ws.sig2, ws.Hh, M);
  return M;
}

void GraspEnergy::evaluateBlock(const EnergyCloud& cloud, const GraspPose* poses, const float* k, long count,
                                Workspace& ws, float* energies, PoseTangent* grads) const {
  const EnergyModelInfo& info = w_.info;
  const Eigen::Matrix3Xf& P = cloud.points();
  const long Q = ws.queries, C = w_.point2.W.rows(), F = info.time_frequencies;
  const float invK = 1.0f / static_cast<float>(info.neighbours);
  const float far_radius = cloud.farRadius() > 0.0f ? cloud.farRadius() : info.far_radius;

  // 1. Per pose: neighbours, point MLP, pooled query features and noise embedding; the far-field term.
  for (long b = 0; b < count; ++b) {
    const GraspPose& H = poses[b];
    findNeighbours(cloud, H, ws, b);
    const long M = pointFeatures(cloud, H, ws, b);
    const int* nb_query = ws.nb_query.data() + b * ws.max_cols;
    auto x0 = ws.X0.col(b);
    x0.head(Q * (C + 1)).setZero();
    for (long m = 0; m < M; ++m) {
      const long i = nb_query[m];
      x0.segment(i * (C + 1), C) += ws.wk[m] * ws.Hh.col(m);
      x0[i * (C + 1) + C] += ws.wk[m];
    }
    x0.head(Q * (C + 1)) *= invK;
    for (long f = 0; f < F; ++f) {
      const float a = k[b] * static_cast<float>(M_PI * std::ldexp(1.0, static_cast<int>(f)));
      x0[Q * (C + 1) + f] = std::sin(a);
      x0[Q * (C + 1) + F + f] = std::cos(a);
    }
    const Eigen::Vector3f c = centre(H);
    const float dist = (c - P.col(ws.nearest[static_cast<std::size_t>(b)])).norm();
    const float sig = info.sigma(k[b]);
    const float excess = std::max(0.0f, dist - far_radius);
    ws.far[b] = excess * excess / (2.0f * sig * sig);
  }

  // 2. The head over the block, as matrix-matrix products.
  const std::size_t L = w_.head.size();
  for (std::size_t l = 0; l < L; ++l) {
    const Eigen::MatrixXf& in = l == 0 ? ws.X0 : ws.X[l - 1];
    ws.Z[l].leftCols(count).noalias() = w_.head[l].W * in.leftCols(count);
    ws.Z[l].leftCols(count).colwise() += w_.head[l].b;
    silu(ws.Z[l], ws.SZ[l], ws.X[l], count);
  }
  for (long b = 0; b < count; ++b) energies[b] = w_.out.W.row(0).dot(ws.X[L - 1].col(b)) + w_.out.b[0] + ws.far[b];
  if (grads == nullptr) return;

  // 3. Backward through the head, then per pose through pooling, point MLP and kernel to the pose.
  for (long b = 0; b < count; ++b) ws.dZ[L - 1].col(b) = w_.out.W.row(0).transpose();
  for (std::size_t l = L; l-- > 0;) {
    siluBackward(ws.dZ[l], ws.Z[l], ws.SZ[l], count);  // dE/dX_l -> dE/dZ_l
    Eigen::MatrixXf& below = l > 0 ? ws.dZ[l - 1] : ws.dX0;
    below.leftCols(count).noalias() = w_.head[l].W.transpose() * ws.dZ[l].leftCols(count);
  }
  for (long b = 0; b < count; ++b) {
    pointFeatures(cloud, poses[b], ws, b);  // recomputed: cheaper than keeping every pose's activations
    poseGradient(cloud, poses[b], ws, b, grads[b]);
    const GraspPose& H = poses[b];
    const Eigen::Vector3f c = centre(H);
    const Eigen::Vector3f to_c = c - P.col(ws.nearest[static_cast<std::size_t>(b)]);
    const float dist = to_c.norm();
    const float excess = std::max(0.0f, dist - far_radius);
    if (excess > 0.0f) {
      const float sig = info.sigma(k[b]);
      const Eigen::Vector3f dc = (excess / (sig * sig)) * to_c / dist;
      grads[b].head<3>() += dc;
      grads[b].tail<3>() += (H.R * w_.grasp_centre).cross(dc);
    }
  }
}

void GraspEnergy::poseGradient(const EnergyCloud& cloud, const GraspPose& H, Workspace& ws, long slot,
                               PoseTangent& grad) const {
  (void)cloud;
  const long Q = ws.queries, C = w_.point2.W.rows();
  const float r = w_.info.radius;
  const float invK = 1.0f / static_cast<float>(w_.info.neighbours);
  const long M = ws.nb_count[static_cast<std::size_t>(slot)];
  const int* nb_query = ws.nb_query.data() + slot * ws.max_cols;
  const auto dx0 = ws.dX0.col(slot);
  // w_m = (1 - s_m)^2 with s_m = |d_m|^2 rho_i: dw/dd_m = -4 (1 - s_m) rho_i d_m, dw/drho_i = -2 (1 - s_m) |d_m|^2.
  ws.drho.setZero();
  for (long m = 0; m < M; ++m) {
    const long i = nb_query[m];
    const auto df = dx0.segment(i * (C + 1), C);
    ws.dH.col(m) = (ws.wk[m] * invK) * df;
    const float dw = (df.dot(ws.Hh.col(m)) + dx0[i * (C + 1) + C]) * invK;
    const float fall = std::max(0.0f, 1.0f - ws.s[m]);
    ws.kernel_grad[m] = dw * (-4.0f) * fall * ws.rho[i];
    ws.drho[i] += dw * (-2.0f) * fall * ws.s[m] / ws.rho[i];
  }
  siluBackward(ws.dH, ws.A2, ws.sig2, M);
  ws.dS1.leftCols(M).noalias() = w_.point2.W.transpose() * ws.dH.leftCols(M);
  siluBackward(ws.dS1, ws.A1, ws.sig1, M);
  Eigen::Vector3f G = Eigen::Vector3f::Zero(), Omega = Eigen::Vector3f::Zero();
  if (w_.info.normal_neighbours > 0) {
    ws.dIn.leftCols(M).noalias() = w_.point1.W.transpose() * ws.dS1.leftCols(M);
    ws.dD.leftCols(M) = ws.dIn.topRows(3).leftCols(M);
    // m = R^T n under exp(dw) R: dm = -R^T (dw x n), so dE/ddw = R (dE/dm x m).
    for (long m = 0; m < M; ++m) {
      const auto f = ws.dIn.col(m).tail<6>();
      const Eigen::Vector3f n = ws.Mn.col(m);
      const Eigen::Vector3f dm(2.0f * n.x() * f[0] + n.y() * f[3] + n.z() * f[4],
                               2.0f * n.y() * f[1] + n.x() * f[3] + n.z() * f[5],
                               2.0f * n.z() * f[2] + n.x() * f[4] + n.y() * f[5]);
      Omega += dm.cross(n);
    }
  } else {
    ws.dD.leftCols(M).noalias() = w_.point1.W.transpose() * ws.dS1.leftCols(M);
  }
  // d_m = R^T (p - R g_i - t) / r under t + dt, exp(dw) R:
  //   dd/ddt = -R^T / r,  dd/ddw = R^T [p - t]x / r, and R^T (p - t) = r d_m + g_i.
  for (long m = 0; m < M; ++m) {
    const Eigen::Vector3f g = ws.dD.col(m) + ws.kernel_grad[m] * ws.D.col(m);
    G += g;
    Omega += g.cross(ws.D.col(m) + w_.query_points.col(nb_query[m]) / r);
  }
  for (long i = 0; i < Q; ++i) {  // the cut point: rho_i = 1 / |d_cut|^2
    if (ws.cut_point[static_cast<std::size_t>(slot * Q + i)] < 0 || ws.drho[i] == 0.0f) continue;
    const Eigen::Vector3f g = (ws.drho[i] * -2.0f * ws.rho[i] * ws.rho[i]) * ws.d_cut.col(i);
    G += g;
    Omega += g.cross(ws.d_cut.col(i) + w_.query_points.col(i) / r);
  }
  grad.head<3>() = -(H.R * G) / r;
  grad.tail<3>() = H.R * Omega;
}

}  // namespace unidiff
