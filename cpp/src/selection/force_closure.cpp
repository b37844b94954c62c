#include "unidiff/selection/force_closure.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace unidiff {

bool antipodal(const Contact& a, const Contact& b, double friction) {
  return antipodalAngle(a, b) <= std::atan(friction);
}

double antipodalAngle(const Contact& a, const Contact& b) {
  const Eigen::Vector3d d = b.point - a.point;
  const double len = d.norm();
  if (!(len > 1e-9)) return M_PI;
  const Eigen::Vector3d u = d / len;  // from a towards b: a pushes along +u, b along -u
  const double angle_a = std::acos(std::clamp(a.normal.dot(u), -1.0, 1.0));
  const double angle_b = std::acos(std::clamp(-b.normal.dot(u), -1.0, 1.0));
  return std::max(angle_a, angle_b);
}

namespace {

/// qhull writes its diagnostics to a FILE*; they are expected (degenerate
/// wrench sets) and must not reach the user's terminal.
FILE* qhullSink() {
  static FILE* sink = std::fopen("/dev/null", "w");
  return sink;
}

}  // namespace

double ferrariCannyEpsilon(const std::vector<Contact>& contacts, const Eigen::Vector3d& centre, double friction,
                           int cone_edges, double characteristic_length) {
  if (contacts.empty() || cone_edges < 3 || !(characteristic_length > 0)) return 0.0;
  const double s = 1.0 / characteristic_length;
  std::vector<coordT> wrenches;
  wrenches.reserve(contacts.size() * static_cast<std::size_t>(cone_edges) * 6);
  for (const Contact& c : contacts) {
    const Eigen::Vector3d n = c.normal.normalized();
    const Eigen::Vector3d u = n.unitOrthogonal();
    const Eigen::Vector3d v = n.cross(u);
    const Eigen::Vector3d r = s * (c.point - centre);
    for (int k = 0; k < cone_edges; ++k) {
      const double t = 2.0 * M_PI * k / cone_edges;
      const Eigen::Vector3d f = n + friction * (std::cos(t) * u + std::sin(t) * v);
      const Eigen::Vector3d tau = r.cross(f);
      for (int i = 0; i < 3; ++i) wrenches.push_back(f[i]);
      for (int i = 0; i < 3; ++i) wrenches.push_back(tau[i]);
    }
  }
  const int n_points = static_cast<int>(wrenches.size() / 6);
  if (n_points < 7) return 0.0;  // a 6-D hull needs at least 7 points
  // Rank < 6 (e.g. two point contacts): the hull is flat and the origin on its boundary at best.
  const Eigen::Map<const Eigen::Matrix<double, 6, Eigen::Dynamic>> W(wrenches.data(), 6, n_points);
  const Eigen::Matrix<double, 6, 6> gram = W * W.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(gram);
  if (eig.eigenvalues()(0) <= 1e-9 * eig.eigenvalues()(5)) return 0.0;

  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, qhullSink());
  char options[] = "qhull QJ";  // joggled input: no facet merging, 40% faster here; rank < 6 is caught above
  const int exit_code = qh_new_qhull(qh, 6, n_points, wrenches.data(), False, options, nullptr, qhullSink());
  double epsilon = 0.0;
  if (exit_code == 0) {
    epsilon = std::numeric_limits<double>::infinity();
    for (facetT* facet = qh->facet_list; facet && facet->next; facet = facet->next) {
      // Facet plane: normal . x + offset = 0 with outward normal; the origin is
      // inside when every offset is negative, at distance -offset.
      epsilon = std::min(epsilon, -facet->offset);
    }
    if (!(epsilon > 0) || !std::isfinite(epsilon)) epsilon = 0.0;
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0, totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return epsilon;
}

}  // namespace unidiff
