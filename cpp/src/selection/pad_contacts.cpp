#include "unidiff/selection/pad_contacts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

namespace unidiff {

namespace {

/// Where a moving box sweeps as the fingers close: its x half-width, z range,
/// and how far its inner face stands back from the pad face (m).
struct Zone {
  double half_x = 0, z_lo = 0, z_hi = 0, inner_offset = 0;
  bool contains(const Eigen::Vector3d& q, double half_open) const {
    return std::abs(q.x()) <= half_x && q.z() >= z_lo && q.z() <= z_hi && std::abs(q.y()) <= half_open + inner_offset;
  }
};

Zone zoneOf(const GripperModel& g, const std::string& name) {
  for (const GripperBox& b : g.boxes()) {
    if (b.name == name && b.side != 0) {
      return {b.size.x() / 2, b.z_centre - b.size.z() / 2, b.z_centre + b.size.z() / 2, b.inner_offset};
    }
  }
  throw std::invalid_argument("gripper " + g.name() + " has no moving box named '" + name + "'");
}

/// Up to `k` patch members spread out over the patch (farthest points in x-z).
std::vector<int> spread(const std::vector<int>& members, const std::vector<Eigen::Vector3d>& local, int k) {
  if (static_cast<int>(members.size()) <= k) return members;
  std::vector<int> chosen{members.front()};
  std::vector<double> d2(members.size(), std::numeric_limits<double>::max());
  while (static_cast<int>(chosen.size()) < k) {
    const Eigen::Vector3d& last = local[static_cast<std::size_t>(chosen.back())];
    std::size_t best = 0;
    double far = -1;
    for (std::size_t i = 0; i < members.size(); ++i) {
      const Eigen::Vector3d& p = local[static_cast<std::size_t>(members[i])];
      d2[i] = std::min(d2[i], std::pow(p.x() - last.x(), 2) + std::pow(p.z() - last.z(), 2));
      if (d2[i] > far) {
        far = d2[i];
        best = i;
      }
    }
    chosen.push_back(members[best]);
  }
  return chosen;
}

int majority(const std::vector<int>& members, const SurfacePoints& s, const std::vector<int>& index) {
  std::map<int, int> votes;
  for (int m : members) ++votes[s.label(static_cast<std::size_t>(index[static_cast<std::size_t>(m)]))];
  int best = -1, n = 0;
  for (const auto& [label, count] : votes) {
    if (count > n) {
      best = label;
      n = count;
    }
  }
  return best;
}

}  // namespace

PadContacts findPadContacts(const GripperModel& gripper, const SurfacePoints& surface, const Isometry3& T_base_grasp,
                            double open_width, const PadContactConfig& cfg) {
  const Zone pad = zoneOf(gripper, "pad");
  const Zone finger = zoneOf(gripper, "finger");
  const double half_open = std::clamp(open_width, gripper.widthMin(), gripper.widthMax()) / 2;
  const double z_lo = std::min(pad.z_lo, finger.z_lo), z_hi = std::max(pad.z_hi, finger.z_hi);
  const double half_x = std::max(pad.half_x, finger.half_x);

  // Candidates: a ball around the closing region, then the exact region test in the grasp frame.
  const Eigen::Vector3d centre_grasp(0, 0, (z_lo + z_hi) / 2);
  const double half_y = half_open + std::max(pad.inner_offset, finger.inner_offset);
  const double radius = std::sqrt(half_x * half_x + half_y * half_y + std::pow((z_hi - z_lo) / 2, 2));
  std::vector<int> candidates;
  surface.radiusSearch(T_base_grasp * centre_grasp, radius, candidates);

  const Isometry3 T_grasp_base = T_base_grasp.inverse();
  // Each point in the closing region, with the y the pad face has when the
  // +y side touches it (plus_y) and when the -y side does (minus_y).
  std::vector<int> index;               // surface index
  std::vector<Eigen::Vector3d> local;   // grasp-frame position
  std::vector<double> plus_y, minus_y;
  std::vector<bool> on_pad;
  for (int c : candidates) {
    const Eigen::Vector3d q = T_grasp_base * surface.point(static_cast<std::size_t>(c));
    const bool in_pad = pad.contains(q, half_open);
    const bool in_finger = !in_pad && finger.contains(q, half_open);
    if (!in_pad && !in_finger) continue;
    const double offset = in_pad ? pad.inner_offset : finger.inner_offset;
    index.push_back(c);
    local.push_back(q);
    plus_y.push_back(q.y() - offset);
    minus_y.push_back(q.y() + offset);
    on_pad.push_back(in_pad);
  }

  PadContacts out;
  if (index.empty()) return out;
  const double y_max = *std::max_element(plus_y.begin(), plus_y.end());
  const double y_min = *std::min_element(minus_y.begin(), minus_y.end());
  out.touching = true;
  out.width = y_max - y_min;

  std::vector<int> plus, minus;  // positions in `local`
  // A pad can only press on surface that faces it (outward normal towards the pad).
  const Eigen::Vector3d y_base = T_base_grasp.linear().col(1);
  for (std::size_t i = 0; i < local.size(); ++i) {
    const double facing = surface.normal(static_cast<std::size_t>(index[i])).dot(y_base);
    // Oriented to the pads, a sign-ambiguous normal faces whichever pad presses on it, unless it is square to both.
    const bool faces_plus = cfg.orient_to_pads ? facing != 0 : facing > 0;
    const bool faces_minus = cfg.orient_to_pads ? facing != 0 : facing < 0;
    if (plus_y[i] >= y_max - cfg.patch_tolerance && faces_plus) plus.push_back(static_cast<int>(i));
    if (minus_y[i] <= y_min + cfg.patch_tolerance && faces_minus) minus.push_back(static_cast<int>(i));
  }
  auto all_on_pad = [&](const std::vector<int>& members) {
    return std::all_of(members.begin(), members.end(), [&](int m) { return on_pad[static_cast<std::size_t>(m)]; });
  };
  out.within_pads = all_on_pad(plus) && all_on_pad(minus);
  // `pad_side` is +1 for the +y pad: the outward normal there faces +y.
  auto contacts = [&](const std::vector<int>& members, double pad_side) {
    std::vector<Contact> cs;
    for (int m : spread(members, local, cfg.max_patch_points)) {
      const auto s = static_cast<std::size_t>(index[static_cast<std::size_t>(m)]);
      Eigen::Vector3d n = surface.normal(s);
      if (cfg.orient_to_pads && pad_side * n.dot(y_base) < 0) n = -n;
      cs.push_back({surface.point(s), -n});
    }
    return cs;
  };
  out.plus = contacts(plus, 1.0);
  out.minus = contacts(minus, -1.0);
  out.part_plus = majority(plus, surface, index);
  out.part_minus = majority(minus, surface, index);
  return out;
}

double largestPatchArea(const GripperModel& gripper, const std::vector<Eigen::Vector3d>& points,
                        const Isometry3& T_base_grasp, double tolerance) {
  const Zone pad = zoneOf(gripper, "pad");
  const double half_open = gripper.widthMax() / 2;
  const Isometry3 T_grasp_base = T_base_grasp.inverse();
  // Points farther than this from the pad zone's centre cannot lie in it.
  const Eigen::Vector3d centre = T_base_grasp * Eigen::Vector3d(0, 0, (pad.z_lo + pad.z_hi) / 2);
  const double reach2 = pad.half_x * pad.half_x + half_open * half_open + std::pow((pad.z_hi - pad.z_lo) / 2, 2);
  std::vector<Eigen::Vector3d> between;
  for (const Eigen::Vector3d& p : points) {
    if ((p - centre).squaredNorm() > reach2) continue;
    const Eigen::Vector3d q = T_grasp_base * p;
    if (pad.contains(q, half_open)) between.push_back(q);
  }
  if (between.empty()) return 0.0;
  double largest = 0.0;
  for (const double side : {1.0, -1.0}) {
    double first = -std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& q : between) first = std::max(first, side * q.y());
    Eigen::AlignedBox2d patch;
    for (const Eigen::Vector3d& q : between)
      if (side * q.y() >= first - tolerance) patch.extend(Eigen::Vector2d(q.x(), q.z()));
    largest = std::max(largest, patch.sizes().prod());
  }
  return largest;
}

}  // namespace unidiff
