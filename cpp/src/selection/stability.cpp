#include "unidiff/selection/stability.hpp"

namespace unidiff {

std::vector<Contact> padContacts(const GripperModel& gripper, const SurfacePoints& surface, const Isometry3& T_base_grasp,
                                 const StabilityConfig& cfg) {
  const PadContacts pc = findPadContacts(gripper, surface, T_base_grasp, gripper.widthMax(), cfg.contacts);
  std::vector<Contact> out = pc.plus;
  out.insert(out.end(), pc.minus.begin(), pc.minus.end());
  return out;
}

double stabilityEpsilon(const std::vector<Contact>& contacts, const Eigen::Vector3d& centre,
                        double characteristic_length, const StabilityConfig& cfg) {
  return ferrariCannyEpsilon(contacts, centre, cfg.force_closure.friction, cfg.force_closure.cone_edges,
                             characteristic_length);
}

bool holdsAlone(const GripperModel& gripper, const SurfacePoints& surface, const Isometry3& T_base_grasp,
                const Eigen::Vector3d& centre, double characteristic_length, const StabilityConfig& cfg) {
  const PadContacts pc = findPadContacts(gripper, surface, T_base_grasp, gripper.widthMax(), cfg.contacts);
  if (pc.plus.empty() || pc.minus.empty()) return false;
  auto mean = [](const std::vector<Contact>& patch) {
    Contact m{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    for (const Contact& c : patch) {
      m.point += c.point / static_cast<double>(patch.size());
      m.normal += c.normal;
    }
    m.normal.normalize();
    return m;
  };
  if (!antipodal(mean(pc.plus), mean(pc.minus), cfg.force_closure.friction)) return false;
  std::vector<Contact> all = pc.plus;
  all.insert(all.end(), pc.minus.begin(), pc.minus.end());
  return stabilityEpsilon(all, centre, characteristic_length, cfg) > cfg.force_closure.min_epsilon;
}

}  // namespace unidiff
