#include <gtest/gtest.h>

#include "unidiff/robot/gripper.hpp"

using namespace unidiff;

TEST(Gripper, DefaultLoadsWithSlot2Range) {
  const GripperModel g = GripperModel::loadDefault();
  EXPECT_NEAR(g.widthMin(), 0.016, 1e-9);
  EXPECT_NEAR(g.widthMax(), 0.0577, 1e-9);
  EXPECT_NEAR(g.T_hand_grasp().translation().z(), 0.1577, 1e-9);
  EXPECT_NEAR(g.graspCentre().z(), -0.0185, 1e-9);
}

TEST(Gripper, PadInnerFacesAreWidthApart) {
  const GripperModel g = GripperModel::loadDefault();
  for (double w : {0.016, 0.03, 0.0577}) {
    for (const GripperBox& b : g.boxes()) {
      if (b.name != "pad") continue;
      const double centre_y = g.T_grasp_box(b, w).translation().y();
      EXPECT_NEAR(std::abs(centre_y) - b.size.y() / 2, w / 2, 1e-12);
      // The pads end at the fingertips (z = 0) in the grasp frame.
      EXPECT_NEAR(b.z_centre + b.size.z() / 2, 0.0, 1e-9);
    }
  }
  // Widths outside the range are clamped.
  const GripperBox& pad = g.boxes().front();
  EXPECT_DOUBLE_EQ(g.T_grasp_box(pad, 1.0).translation().y(), g.T_grasp_box(pad, g.widthMax()).translation().y());
}
