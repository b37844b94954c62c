// Contacts, antipodality and Ferrari-Canny force closure on hand-made cases.
#include <gtest/gtest.h>

#include <random>

#include "support/box_surface.hpp"
#include "unidiff/dataset/grasp_label.hpp"
#include "unidiff/selection/force_closure.hpp"
#include "unidiff/selection/pad_contacts.hpp"

using namespace unidiff;
using unidiff::test::boxSurface;

namespace {

Contact c(double x, double y, double z, double nx, double ny, double nz) {
  return {Eigen::Vector3d(x, y, z), Eigen::Vector3d(nx, ny, nz).normalized()};
}

}  // namespace

TEST(ForceClosure, OpposedPadPatchesOnABoxAreInForceClosureSameFaceIsNot) {
  // Two pads 2 cm apart, each a 2 x 2 cm patch of 4 contacts, pushing inwards along y.
  std::vector<Contact> opposed, same_face;
  for (double x : {-0.01, 0.01}) {
    for (double z : {-0.01, 0.01}) {
      opposed.push_back(c(x, 0.01, z, 0, -1, 0));
      opposed.push_back(c(x, -0.01, z, 0, 1, 0));
      same_face.push_back(c(x, 0.01, z, 0, -1, 0));
      same_face.push_back(c(x + 0.005, 0.01, z, 0, -1, 0));
    }
  }
  const Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  EXPECT_GT(ferrariCannyEpsilon(opposed, centre, 0.5, 8, 0.05), 0.01);
  EXPECT_EQ(ferrariCannyEpsilon(same_face, centre, 0.5, 8, 0.05), 0.0);
  // Two point contacts cannot resist torque about their axis: rank < 6.
  EXPECT_EQ(ferrariCannyEpsilon({c(0, 0.01, 0, 0, -1, 0), c(0, -0.01, 0, 0, 1, 0)}, centre, 0.5, 8, 0.05), 0.0);
  // More friction, a larger epsilon.
  EXPECT_GT(ferrariCannyEpsilon(opposed, centre, 1.0, 8, 0.05), ferrariCannyEpsilon(opposed, centre, 0.3, 8, 0.05));
}

TEST(ForceClosure, AntipodalTestFollowsTheFrictionCone) {
  const Contact a = c(0, 0.01, 0, 0, -1, 0), b = c(0, -0.01, 0, 0, 1, 0);
  EXPECT_NEAR(antipodalAngle(a, b), 0.0, 1e-12);
  EXPECT_TRUE(antipodal(a, b, 0.1));
  // Tilt one normal by 30 degrees: antipodal for mu >= tan(30 deg) = 0.577 only.
  const Contact tilted = c(0, -0.01, 0, std::sin(M_PI / 6), std::cos(M_PI / 6), 0);
  EXPECT_NEAR(antipodalAngle(a, tilted), M_PI / 6, 1e-9);
  EXPECT_FALSE(antipodal(a, tilted, 0.5));
  EXPECT_TRUE(antipodal(a, tilted, 0.6));
  // Same face: pushing the same way.
  EXPECT_GT(antipodalAngle(a, c(0, -0.01, 0, 0, -1, 0)), M_PI / 2);
}

TEST(PadContacts, AThinBoxBetweenThePadsIsTouchedOnBothFacesAtItsThickness) {
  const GripperModel g = GripperModel::loadDefault();
  // 3 x 2 x 3 cm box centred at the grasp centre of the identity pose.
  const Eigen::Vector3d centre = g.graspCentre();
  const SurfacePoints box = boxSurface(centre - Eigen::Vector3d(0.015, 0.01, 0.015), centre + Eigen::Vector3d(0.015, 0.01, 0.015), 0.001);
  const PadContacts pc = findPadContacts(g, box, Isometry3::Identity(), g.widthMax());
  ASSERT_TRUE(pc.touching);
  EXPECT_NEAR(pc.width, 0.02, 1e-9);
  EXPECT_TRUE(pc.within_pads);
  ASSERT_FALSE(pc.plus.empty());
  for (const Contact& k : pc.plus) EXPECT_NEAR(k.normal.y(), -1.0, 1e-12);
  for (const Contact& k : pc.minus) EXPECT_NEAR(k.normal.y(), 1.0, 1e-12);
  const GraspLabel l = labelGrasp(g, [](const Isometry3&, double) { return false; }, box, Isometry3::Identity(), g.widthMax(), 0.05, {});
  EXPECT_TRUE(l.force_closure);
  EXPECT_NEAR(l.antipodal_angle, 0.0, 1e-9);
  EXPECT_TRUE(l.positive());
  // Rotated about the approach axis by 90 degrees the box is 3 cm thick for the pads.
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = centre - T.linear() * centre;  // rotate about the grasp centre
  EXPECT_NEAR(findPadContacts(g, box, T, g.widthMax()).width, 0.03, 1e-9);
}

TEST(PadContacts, ABoxWiderThanTheOpeningOrBesideTheFingersIsNoGrasp) {
  const GripperModel g = GripperModel::loadDefault();
  const Eigen::Vector3d centre = g.graspCentre();
  // Beside the pads (5 cm off along x): nothing between them.
  const SurfacePoints aside = boxSurface(centre + Eigen::Vector3d(0.04, -0.01, -0.01), centre + Eigen::Vector3d(0.06, 0.01, 0.01), 0.001);
  EXPECT_FALSE(findPadContacts(g, aside, Isometry3::Identity(), g.widthMax()).touching);
  // A 1 cm box seen only by the recessed fingers above the pads: not within the pads.
  const Eigen::Vector3d deep(0, 0, -0.07);
  const SurfacePoints high = boxSurface(deep - Eigen::Vector3d(0.003, 0.035, 0.01), deep + Eigen::Vector3d(0.003, 0.035, 0.01), 0.001);
  const PadContacts pc = findPadContacts(g, high, Isometry3::Identity(), g.widthMax());
  EXPECT_TRUE(pc.touching);
  EXPECT_FALSE(pc.within_pads);
}
