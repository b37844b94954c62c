#include "unidiff/dataset/grasp_label.hpp"

namespace unidiff {

const std::vector<std::string>& labelColumns() {
  static const std::vector<std::string> columns = {
      "kind", "positive", "collision_free", "touching", "within_pads", "width_ok", "force_closure",
      "width", "epsilon", "antipodal_angle", "part_plus", "part_minus"};
  return columns;
}

std::vector<float> labelRow(const GraspLabel& l, int kind) {
  auto b = [](bool v) { return v ? 1.0f : 0.0f; };
  return {static_cast<float>(kind), b(l.positive()), b(l.collision_free), b(l.touching), b(l.within_pads),
          b(l.width_ok), b(l.force_closure), static_cast<float>(l.width), static_cast<float>(l.epsilon),
          static_cast<float>(l.antipodal_angle), static_cast<float>(l.part_plus), static_cast<float>(l.part_minus)};
}

namespace {
Contact meanContact(const std::vector<Contact>& patch) {
  Contact c{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (const Contact& p : patch) {
    c.point += p.point;
    c.normal += p.normal;
  }
  c.point /= static_cast<double>(patch.size());
  c.normal.normalize();
  return c;
}
}  // namespace

GraspLabel labelGrasp(const GripperModel& gripper, const std::function<bool(const Isometry3&, double)>& collides,
                      const SurfacePoints& surface, const Isometry3& T_base_grasp, double open_width,
                      double characteristic_length, const LabelConfig& cfg) {
  GraspLabel l;
  l.collision_free = !collides(T_base_grasp, open_width);
  const PadContacts pc = findPadContacts(gripper, surface, T_base_grasp, open_width, cfg.contacts);
  l.touching = pc.touching && !pc.plus.empty() && !pc.minus.empty();
  if (!l.touching) return l;
  l.width = pc.width;
  l.within_pads = pc.within_pads;
  l.width_ok = pc.width >= gripper.widthMin() + cfg.min_squeeze && pc.width <= open_width;
  l.part_plus = pc.part_plus;
  l.part_minus = pc.part_minus;
  l.antipodal_angle = antipodalAngle(meanContact(pc.plus), meanContact(pc.minus));
  // The wrench hull is the costly part (a 6-D qhull): evaluated only for grasps
  // that pass every other check, the only ones force closure can make positive.
  if (!l.collision_free || !l.width_ok || !l.within_pads) return l;
  std::vector<Contact> all = pc.plus;
  all.insert(all.end(), pc.minus.begin(), pc.minus.end());
  const Eigen::Vector3d centre = T_base_grasp * gripper.graspCentre();
  l.epsilon = ferrariCannyEpsilon(all, centre, cfg.force_closure.friction, cfg.force_closure.cone_edges, characteristic_length);
  l.force_closure = l.epsilon > cfg.force_closure.min_epsilon;
  return l;
}

}  // namespace unidiff
