#include "unidiff/selection/stability.hpp"

namespace unidiff {

std::vector<Contact> padContacts(const GripperModel& gripper, const SurfacePoints& surface, const Isometry3& T_base_grasp,
                                 const StabilityConfig& cfg) {
  const PadContacts pc = findPadContacts(gripper, surface, T_base_grasp, gripper.widthMax(), cfg.contacts);
  std::vector<Contact> out = pc.plus;
  out.insert(out.end(), pc.minus.begin(), pc.minus.end());
  return out;
}

}  // namespace unidiff
