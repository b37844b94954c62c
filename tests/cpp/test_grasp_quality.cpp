// Contacts, antipodality, Ferrari-Canny force closure and centring between
// the pads on hand-made cases.
#include <gtest/gtest.h>

#include <random>

#include "support/box_surface.hpp"
#include "unidiff/dataset/grasp_label.hpp"
#include "unidiff/selection/force_closure.hpp"
#include "unidiff/selection/pad_contacts.hpp"
#include "unidiff/selection/part_hit.hpp"
#include "unidiff/selection/single_arm.hpp"
#include "unidiff/collision/cloud_collider.hpp"
#include "unidiff/collision/occlusion_shadow.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/robot/gripper.hpp"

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

TEST(PadContacts, AFlatFaceGivesTheLargePatchAnEdgeAThinStrip) {
  const GripperModel g = GripperModel::loadDefault();
  const Eigen::Vector3d centre = g.graspCentre();
  // A bar 30 mm along x with a 20 x 20 mm cross-section, its surface every 1 mm, at the grasp centre.
  const SurfacePoints bar = boxSurface(centre - Eigen::Vector3d(0.015, 0.01, 0.01), centre + Eigen::Vector3d(0.015, 0.01, 0.01), 0.001);
  std::vector<Eigen::Vector3d> square, turned;
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (std::size_t i = 0; i < bar.size(); ++i) {
    square.push_back(bar.point(i));
    turned.push_back(centre + R * (bar.point(i) - centre));
  }
  const double tolerance = 0.003;
  // Square to the pads, each pad closes on a 30 x 20 mm face.
  EXPECT_NEAR(largestPatchArea(g, square, Isometry3::Identity(), tolerance), 0.030 * 0.020, 1e-9);
  // Turned by 45 degrees about x, each pad meets an edge: the faces leave it at 45 degrees, so within 3 mm
  // of the edge they span 2 x 3 mm of z.
  EXPECT_NEAR(largestPatchArea(g, turned, Isometry3::Identity(), tolerance), 0.030 * 0.006, 0.030 * 0.002);
  // Seen from one side only (the +y half), the seen face still gives its patch; beside the pads, nothing does.
  std::vector<Eigen::Vector3d> seen;
  for (const Eigen::Vector3d& p : square)
    if (p.y() > centre.y()) seen.push_back(p);
  EXPECT_NEAR(largestPatchArea(g, seen, Isometry3::Identity(), tolerance), 0.030 * 0.020, 1e-9);
  EXPECT_EQ(largestPatchArea(g, square, Isometry3(Eigen::Translation3d(0.1, 0, 0)), tolerance), 0.0);
}

TEST(SelectionOrder, RisksFirstThenAPadPatchThenEnergy) {
  SelectionConfig cfg;
  auto candidate = [](double energy, double off_part, double hidden, double patch) {
    Candidate c;
    c.energy = energy;
    c.off_part = off_part;
    c.pads_hidden = hidden;
    c.patch_area = patch;
    return c;
  };
  const double far = 0.05, near = 0.005, shallow = 0.005, deep = 0.03, wide = 6e-4, thin = 1e-4;
  const std::vector<Candidate> cs = {
      candidate(-6.0, near, shallow, wide),  // 0: one risk (centred near the rest of the object)
      candidate(-5.0, far, shallow, thin),   // 1: no risk, thin patch
      candidate(-4.0, far, shallow, wide),   // 2: no risk, wide patch
      candidate(-4.5, far, shallow, wide),   // 3: no risk, wide patch, lower energy than 2
      candidate(-7.0, near, deep, wide),     // 4: both risks
      candidate(-3.0, far, shallow, std::numeric_limits<double>::infinity()),  // 5: patch not measured (baselines)
  };
  cfg.min_patch_area = 3e-4;  // the default
  EXPECT_EQ(selectionOrder(cs, cfg), (std::vector<std::size_t>{3, 2, 5, 1, 0, 4}));
  // The first tier is what stops the planner drawing more batches (SelectionConfig::extra_rounds).
  const std::vector<bool> first_tier = {false, false, true, true, false, true};
  for (std::size_t i = 0; i < cs.size(); ++i) EXPECT_EQ(wellPlaced(cs[i], cfg), first_tier[i]) << i;
  EXPECT_EQ(risks(cs[0], cfg), 1);
  EXPECT_EQ(risks(cs[4], cfg), 2);
  EXPECT_EQ(risks(Candidate{}, cfg), 0);  // unmeasured: no risk
  cfg.min_patch_area = 0;  // energy alone within the risks
  EXPECT_EQ(selectionOrder(cs, cfg), (std::vector<std::size_t>{1, 3, 2, 5, 0, 4}));
}

namespace {
/// Both faces of an upright plate 12 mm thick (y = +-6 mm), 6 x 6 cm, every 1 mm.
pcl::PointCloud<pcl::PointXYZ> plate() {
  pcl::PointCloud<pcl::PointXYZ> c;
  for (double x = -0.03; x <= 0.03; x += 0.001)
    for (double z = -0.03; z <= 0.03; z += 0.001)
      for (double y : {-0.006, 0.006}) c.push_back(pcl::PointXYZ(float(x), float(y), float(z)));
  return c;
}
/// Top-down across the plate (fingers closing along base y), the grasp
/// centre at the plate's middle height and `dy` m beside its mid-plane.
Candidate acrossThePlate(double dy) {
  Isometry3 T = Isometry3::Identity();
  T.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();  // grasp z = base -z, y = base -y
  T.translation() = Eigen::Vector3d(0, dy, -0.0185);  // the centre is 18.5 mm behind the fingertips
  return {T, 0.0, 0.0};
}
}  // namespace

namespace {
std::vector<Eigen::Vector3d> asVectors(const pcl::PointCloud<pcl::PointXYZ>& c) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : c.points) out.emplace_back(p.x, p.y, p.z);
  return out;
}
/// Centring only, moving at most `max_shift`.
PadPlacementConfig centring(double max_shift) {
  PadPlacementConfig cfg;
  cfg.max_shift = max_shift;
  cfg.seen_side_cos = 0;
  return cfg;
}
}  // namespace

TEST(PlaceBetweenPads, AnOffCentreGraspIsMovedUntilThePlateSitsMidwayBetweenThePads) {
  const GripperModel gripper = GripperModel::loadDefault();
  const CloudCollider scene(GripperCollisionModel(gripper), plate(), CollisionConfig{});
  const std::vector<Eigen::Vector3d> seen = asVectors(plate());
  const Eigen::Vector3d above(0, 0, 1.0);  // the camera looks down the approach: no pad faces it
  // The pads' inner faces are 28.85 mm either side of the centre. 16 mm off,
  // the plate spans 10 .. 22 mm on one side: clear, but 6.85 mm from one pad
  // and 38.85 mm from the other. 26 mm off, a pad is in the plate.
  std::vector<Candidate> c = {acrossThePlate(0.016), acrossThePlate(0.0), acrossThePlate(0.026)};
  ASSERT_FALSE(scene.collides(c[0].T_base_grasp, gripper.widthMax()));
  ASSERT_TRUE(scene.collides(c[2].T_base_grasp, gripper.widthMax()));
  const auto span = closingSpan(gripper, scene.points(), c[0].T_base_grasp);
  ASSERT_TRUE(span);
  EXPECT_NEAR(span->first, 0.010, 1e-6);
  EXPECT_NEAR(span->second, 0.022, 1e-6);
  // At most 10 mm: nothing moves (the first is 16 mm off, the second centred).
  std::vector<Candidate> capped = c;
  EXPECT_EQ(placeBetweenPads(capped, gripper, scene, seen, above, centring(0.010)).moved, 0);
  EXPECT_TRUE(capped[0].T_base_grasp.isApprox(c[0].T_base_grasp));
  // At most 20 mm: the first moves onto the plate's mid-plane, turning not
  // at all. The third sees only the near face (the far one is in its pad), at
  // 20 mm: it moves there, out of the plate. The second was centred already.
  // The default placement does the same here: the camera is square to the closing axis.
  PadPlacementConfig by_default;
  by_default.max_shift = 0.020;
  for (const PadPlacementConfig& cfg : {centring(0.020), by_default}) {
    std::vector<Candidate> moved = c;
    EXPECT_EQ(placeBetweenPads(moved, gripper, scene, seen, above, cfg).moved, 2);
    EXPECT_NEAR(moved[0].T_base_grasp.translation().y(), 0.0, 1e-6);
    EXPECT_TRUE(moved[0].T_base_grasp.linear().isApprox(c[0].T_base_grasp.linear()));
    EXPECT_NEAR(moved[1].T_base_grasp.translation().y(), 0.0, 1e-6);
    EXPECT_NEAR(moved[2].T_base_grasp.translation().y(), 0.006, 1e-6);
    for (const Candidate& m : moved) EXPECT_FALSE(scene.collides(m.T_base_grasp, gripper.widthMax()));
  }
  // A target that ends 10 mm from the plate's mid-plane: the first and the
  // third are on it and would leave it, so they stay.
  std::vector<Candidate> kept = c;
  const auto beside_the_plate = [](const Isometry3& T) { return T.translation().y() > 0.010; };
  EXPECT_EQ(placeBetweenPads(kept, gripper, scene, seen, above, centring(0.020), beside_the_plate).moved, 0);
  for (std::size_t i = 0; i < c.size(); ++i) EXPECT_TRUE(kept[i].T_base_grasp.isApprox(c[i].T_base_grasp));
  std::vector<Candidate> off = c;
  EXPECT_EQ(placeBetweenPads(off, gripper, scene, seen, above, centring(0.0)).moved, 0);
}

TEST(PlaceBetweenPads, ASlabSeenFromOneFaceGivesTheUnseenSideTheRestOfTheOpening) {
  const GripperModel gripper = GripperModel::loadDefault();
  const GripperCollisionModel model(gripper);
  // A slab 40 mm thick, y from -34 to +6 mm (filled every 2 mm); the camera,
  // 1 m along +y, sees the +y face only and casts the default 15 mm shadow
  // behind it.
  pcl::PointCloud<pcl::PointXYZ> seen_face, slab;
  for (double x = -0.03; x <= 0.03 + 1e-9; x += 0.001) {
    for (double z = -0.03; z <= 0.03 + 1e-9; z += 0.001) seen_face.push_back(pcl::PointXYZ(float(x), 0.006f, float(z)));
  }
  for (double x = -0.03; x <= 0.03 + 1e-9; x += 0.002)
    for (double y = -0.034; y <= 0.006 + 1e-9; y += 0.002)
      for (double z = -0.03; z <= 0.03 + 1e-9; z += 0.002) slab.push_back(pcl::PointXYZ(float(x), float(y), float(z)));
  const Eigen::Vector3d camera(0, 1.0, 0);
  const std::vector<Eigen::Vector3d> seen = asVectors(seen_face);
  pcl::PointCloud<pcl::PointXYZ> occupied = seen_face;
  occupied += occlusionShadow(seen, camera, ShadowConfig{});
  const CloudCollider view(model, occupied, CollisionConfig{});
  const CloudCollider truth(model, slab, CollisionConfig{});
  // 10 mm to the unseen side of the seen face, across the slab: clear of it,
  // the near pad 12.85 mm from the seen face, the far one 4.85 mm beyond the back.
  const std::vector<Candidate> c = {acrossThePlate(-0.010)};
  ASSERT_FALSE(view.collides(c[0].T_base_grasp, gripper.widthMax()));
  ASSERT_FALSE(truth.collides(c[0].T_base_grasp, gripper.widthMax()));

  // Centring puts the seen face and its shadow (y = -9 .. 6 mm) midway: the
  // far pad's face at -30.4 mm, its body in the unseen back face.
  std::vector<Candidate> centred = c;
  EXPECT_EQ(placeBetweenPads(centred, gripper, view, seen, camera, centring(0.015)).moved, 1);
  EXPECT_NEAR(centred[0].T_base_grasp.translation().y(), -0.0015, 5e-4);
  EXPECT_TRUE(truth.collides(centred[0].T_base_grasp, gripper.widthMax()));

  // The closing axis points at the camera: the seen-side pad goes 6 mm
  // beyond the seen face (its face at y = 12 mm, the centre 28.85 mm below),
  // and the far pad has 11.7 mm to spare below the true back face.
  std::vector<Candidate> placed = c;
  EXPECT_EQ(placeBetweenPads(placed, gripper, view, seen, camera, PadPlacementConfig{}).moved, 1);
  EXPECT_NEAR(placed[0].T_base_grasp.translation().y(), 0.012 - gripper.widthMax() / 2, 1e-6);
  EXPECT_TRUE(placed[0].T_base_grasp.linear().isApprox(c[0].T_base_grasp.linear()));
  EXPECT_FALSE(truth.collides(placed[0].T_base_grasp, gripper.widthMax()));

  // Seen from above the approach, the same grasp is centred.
  std::vector<Candidate> from_above = c;
  EXPECT_EQ(placeBetweenPads(from_above, gripper, view, seen, Eigen::Vector3d(0, 0, 1.0), PadPlacementConfig{}).moved, 1);
  EXPECT_TRUE(from_above[0].T_base_grasp.isApprox(centred[0].T_base_grasp));
}

TEST(Squeezes, ASlabSeenFromOneFaceSqueezesOnlyWhenItsShadowCounts) {
  // What a dual-arm pinch across a slab from its edge sees: one face (y = 6
  // mm, the camera 1 m along +y, square to it) and nothing of the thickness.
  const GripperModel gripper = GripperModel::loadDefault();
  std::vector<Eigen::Vector3d> face;
  for (double x = -0.03; x <= 0.03 + 1e-9; x += 0.001)
    for (double z = -0.03; z <= 0.03 + 1e-9; z += 0.001) face.emplace_back(x, 0.006, z);
  const Eigen::Vector3d camera(0, 1.0, 0);
  const Isometry3 T = acrossThePlate(-0.010).T_base_grasp;
  EXPECT_NEAR(*closingExtent(gripper, face, T), 0.0, 1e-6);
  EXPECT_FALSE(squeezes(gripper, face, T, 0.002));
  const auto with_shadow = [&](double depth) {
    ShadowConfig cfg;
    cfg.depth = depth;
    std::vector<Eigen::Vector3d> out = face;
    for (const auto& p : occlusionShadow(face, camera, cfg).points) out.emplace_back(p.x, p.y, p.z);
    return out;
  };
  // The dual-arm shadow (35 mm) spans more than the closed gap (16 mm) and
  // the 2 mm squeeze; the single-arm one (15 mm) less.
  EXPECT_NEAR(*closingExtent(gripper, with_shadow(ShadowConfig{}.depth_dual), T), 0.033, 0.0015);
  EXPECT_TRUE(squeezes(gripper, with_shadow(ShadowConfig{}.depth_dual), T, 0.002));
  EXPECT_FALSE(squeezes(gripper, with_shadow(ShadowConfig{}.depth), T, 0.002));
}

TEST(Squeezes, TheShadowCountsOnlyForClosingAxesNearUp) {
  // The top of a wall 10 mm thick (z = 0), seen from above and in front as
  // the rig's camera sees the table; its side faces unseen.
  const GripperModel gripper = GripperModel::loadDefault();
  std::vector<Eigen::Vector3d> top;
  for (double x = 0.0; x <= 0.1 + 1e-9; x += 0.001)
    for (double y = -0.005; y <= 0.005 + 1e-9; y += 0.001) top.emplace_back(x, y, 0.0);
  std::vector<Eigen::Vector3d> with_shadow = top;
  ShadowConfig dual;
  dual.depth = dual.depth_dual;
  for (const auto& p : occlusionShadow(top, Eigen::Vector3d(-0.7, 0, 0.9), dual).points)
    with_shadow.emplace_back(p.x, p.y, p.z);
  const Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  // Approaching along base +x into the wall's end, closing along base z,
  // the pads' region over its first 30 mm; then turned about the approach.
  const auto pinch = [](double tilt_deg) {
    Isometry3 T = Isometry3::Identity();
    T.linear().col(0) = Eigen::Vector3d(0, 1, 0);
    T.linear().col(1) = Eigen::Vector3d(0, 0, 1);
    T.linear().col(2) = Eigen::Vector3d(1, 0, 0);
    T.translation() = Eigen::Vector3d(0.03, 0, -0.010);
    return T * Isometry3(Eigen::AngleAxisd(tilt_deg * M_PI / 180, Eigen::Vector3d::UnitZ()));
  };
  // Square across the top: only the shadow gives it something to squeeze.
  EXPECT_FALSE(squeezesCreditingShadow(gripper, top, with_shadow, up, 0.0, pinch(0), 0.002));
  EXPECT_TRUE(squeezesCreditingShadow(gripper, top, with_shadow, up, 30.0, pinch(0), 0.002));
  EXPECT_TRUE(squeezes(gripper, with_shadow, pinch(45), 0.002));
  // Tilted 45 degrees across the wall: the shadow counts only when the tilt is allowed;
  // what was seen spans 7 mm.
  EXPECT_NEAR(*closingExtent(gripper, top, pinch(45)), 0.010 * std::sqrt(0.5), 1e-3);
  EXPECT_FALSE(squeezesCreditingShadow(gripper, top, with_shadow, up, 30.0, pinch(45), 0.002));
  EXPECT_TRUE(squeezesCreditingShadow(gripper, top, with_shadow, up, 60.0, pinch(45), 0.002));
}

namespace {
/// The surface of a bar lying along base x (20 cm long), `width` across (y)
/// and 12 mm tall, centred on the origin, every 1 mm.
std::vector<Eigen::Vector3d> barAlongX(double width) {
  std::vector<Eigen::Vector3d> out;
  for (double x = -0.1; x <= 0.1 + 1e-9; x += 0.001) {
    for (double y = -width / 2; y <= width / 2 + 1e-9; y += 0.001)
      for (double z : {-0.006, 0.006}) out.emplace_back(x, y, z);
    for (double z = -0.006; z <= 0.006 + 1e-9; z += 0.001)
      for (double y : {-width / 2, width / 2}) out.emplace_back(x, y, z);
  }
  return out;
}
/// acrossThePlate(0) (top-down, closing along base y: square to a bar along
/// x) turned about its approach axis by `deg` degrees.
Isometry3 topDownTurned(double deg) {
  return acrossThePlate(0.0).T_base_grasp * Isometry3(Eigen::AngleAxisd(deg * M_PI / 180, Eigen::Vector3d::UnitZ()));
}
}  // namespace

TEST(NarrowestTurn, APinchAcrossABarAtAnAngleIsTurnedSquareToIt) {
  const GripperModel gripper = GripperModel::loadDefault();
  const std::vector<Eigen::Vector3d> bar = barAlongX(0.020);
  const double min_extent = gripper.widthMin() + 0.002;
  for (double deg : {40.0, -25.0, 55.0, 85.0}) {
    const Isometry3 T = topDownTurned(deg);
    ASSERT_GT(*closingExtent(gripper, bar, T), 0.035) << deg;  // the pads would meet the bar's edges far apart
    const auto turned = narrowestTurn(gripper, bar, T, PadPlacementConfig{}, min_extent);
    ASSERT_TRUE(turned) << deg;
    // Square to the bar again (to the 5 degree step), the approach and the centre where they were.
    EXPECT_GT(std::abs(turned->linear().col(1).dot(Eigen::Vector3d::UnitY())), std::cos(2.5 * M_PI / 180)) << deg;
    EXPECT_TRUE(turned->linear().col(2).isApprox(T.linear().col(2), 1e-12));
    EXPECT_TRUE((*turned * gripper.graspCentre()).isApprox(T * gripper.graspCentre(), 1e-12));
    EXPECT_NEAR(*closingExtent(gripper, bar, *turned), 0.020, 1e-6) << deg;
  }
  // Beyond the largest turn, the best it can do: 60 of the 70.
  PadPlacementConfig sixty;
  sixty.max_turn_deg = 60;
  const auto part_way = narrowestTurn(gripper, bar, topDownTurned(70), sixty, min_extent);
  ASSERT_TRUE(part_way);
  EXPECT_NEAR(std::abs(part_way->linear().col(1).dot(Eigen::Vector3d::UnitY())), std::cos(10 * M_PI / 180), 1e-9);
  PadPlacementConfig off;
  off.max_turn_deg = 0;
  EXPECT_FALSE(narrowestTurn(gripper, bar, topDownTurned(40), off, min_extent));
}

TEST(NarrowestTurn, LeavesASquarePinchARoundPartAndABarTooThinToSqueeze) {
  const GripperModel gripper = GripperModel::loadDefault();
  const double min_extent = gripper.widthMin() + 0.002;
  // Square already: turning only widens it.
  EXPECT_FALSE(narrowestTurn(gripper, barAlongX(0.020), topDownTurned(0), PadPlacementConfig{}, min_extent));
  // Within the 3 mm that a turn must gain: 20 mm square, 22.2 mm at 3 degrees
  // off (the pads are 42 mm wide: 20 / cos 3 + 42 tan 3); 23.7 mm at 5 degrees is turned.
  EXPECT_FALSE(narrowestTurn(gripper, barAlongX(0.020), topDownTurned(3), PadPlacementConfig{}, min_extent));
  EXPECT_TRUE(narrowestTurn(gripper, barAlongX(0.020), topDownTurned(5), PadPlacementConfig{}, min_extent));
  // An upright cylinder 30 mm across, seen all round: as wide every way.
  std::vector<Eigen::Vector3d> cylinder;
  for (int k = 0; k < 360; ++k)
    for (double z = -0.03; z <= 0.03 + 1e-9; z += 0.002)
      cylinder.emplace_back(0.015 * std::cos(k * M_PI / 180), 0.015 * std::sin(k * M_PI / 180), z);
  EXPECT_FALSE(narrowestTurn(gripper, cylinder, topDownTurned(30), PadPlacementConfig{}, min_extent));
  // A bar 12 mm across: square, the pads would close on it without squeezing
  // (they close to 16 mm), so a pinch at 50 degrees is not turned to a
  // narrower angle that still squeezes.
  EXPECT_FALSE(narrowestTurn(gripper, barAlongX(0.012), topDownTurned(50), PadPlacementConfig{}, min_extent));
  // No point between the pads: nothing to turn to.
  EXPECT_FALSE(narrowestTurn(gripper, {}, topDownTurned(40), PadPlacementConfig{}, min_extent));
}

TEST(PlaceBetweenPads, TakesACandidatesTurnOnlyWhereTheTurnedGripperIsClear) {
  const GripperModel gripper = GripperModel::loadDefault();
  const GripperCollisionModel model(gripper);
  const std::vector<Eigen::Vector3d> bar = barAlongX(0.020);
  Candidate c{topDownTurned(40), 0.0, 0.0};
  c.turn = narrowestTurn(gripper, bar, c.T_base_grasp, PadPlacementConfig{}, gripper.widthMin() + 0.002);
  ASSERT_TRUE(c.turn);
  pcl::PointCloud<pcl::PointXYZ> seen;
  for (const auto& p : bar) seen.push_back(pcl::PointXYZ(float(p.x()), float(p.y()), float(p.z())));
  const Eigen::Vector3d above(0, 0, 1.0);
  std::vector<Candidate> clear = {c};
  const Placed placed = placeBetweenPads(clear, gripper, CloudCollider(model, seen, CollisionConfig{}), bar, above,
                                         PadPlacementConfig{});
  EXPECT_EQ(placed.turned, 1);
  EXPECT_TRUE(clear[0].T_base_grasp.isApprox(*c.turn, 1e-9));  // centred already: it does not move
  EXPECT_EQ(placed.moved, 0);
  // A post where the turned +y pad would be (its centre, base frame), and
  // nowhere near the gripper as sampled: the candidate stays as it was.
  const Eigen::Vector3d pad = *c.turn * Eigen::Vector3d(0, gripper.widthMax() / 2 + 0.003, -0.0185);
  ASSERT_FALSE(CloudCollider(model, [&] {
                 pcl::PointCloud<pcl::PointXYZ> post;
                 post.push_back(pcl::PointXYZ(float(pad.x()), float(pad.y()), float(pad.z())));
                 return post;
               }(), CollisionConfig{}).collides(c.T_base_grasp, gripper.widthMax()));
  pcl::PointCloud<pcl::PointXYZ> with_post = seen;
  for (int k = 0; k < 5; ++k) with_post.push_back(pcl::PointXYZ(float(pad.x()), float(pad.y()), float(pad.z() + 0.002 * k)));
  std::vector<Candidate> blocked = {c};
  EXPECT_EQ(placeBetweenPads(blocked, gripper, CloudCollider(model, with_post, CollisionConfig{}), bar, above,
                             PadPlacementConfig{})
                .turned,
            0);
  EXPECT_TRUE(blocked[0].T_base_grasp.linear().isApprox(c.T_base_grasp.linear(), 1e-12));
}

TEST(PlaceBetweenPads, RejectsNegativeOrNonFiniteSettings) {
  PadPlacementConfig ok;
  EXPECT_NO_THROW(ok.validate());
  for (auto bad : {+[](PadPlacementConfig& c) { c.max_shift = -0.01; },
                   +[](PadPlacementConfig& c) { c.seen_side_cos = 1.5; },
                   +[](PadPlacementConfig& c) { c.seen_clearance = std::nan(""); },
                   +[](PadPlacementConfig& c) { c.max_turn_deg = 200; },
                   +[](PadPlacementConfig& c) { c.turn_step_deg = 0; },
                   +[](PadPlacementConfig& c) { c.min_narrowing = -0.001; }}) {
    PadPlacementConfig c;
    bad(c);
    EXPECT_THROW(c.validate(), InputError);
  }
}

TEST(PadsHiddenDepth, APadUnderAPlateSeenFromAboveIsHiddenByTheGapToThePlate) {
  const GripperModel gripper = GripperModel::loadDefault();
  const Eigen::Vector3d camera(0, 0, 1.0);
  std::vector<Eigen::Vector3d> plate;  // 10 x 10 cm at z = 0, seen from above
  for (double x = -0.05; x <= 0.05 + 1e-9; x += 0.002)
    for (double y = -0.05; y <= 0.05 + 1e-9; y += 0.002) plate.emplace_back(x, y, 0.0);
  // Approach along base +x (sideways), fingers closing along base z: the lower
  // pad's far face is widthMax/2 + pad thickness under the centre.
  Isometry3 T = Isometry3::Identity();
  T.linear().col(0) = Eigen::Vector3d::UnitY();
  T.linear().col(1) = Eigen::Vector3d::UnitZ();
  T.linear().col(2) = Eigen::Vector3d::UnitX();
  T.translation() = Eigen::Vector3d(0.0, 0.0, 0.0);  // centre at the plate: the lower pad under it
  const double lower_face = gripper.widthMax() / 2 + 0.0065;
  EXPECT_NEAR(padsHiddenDepth(gripper, plate, camera, T, 0.004), lower_face, 2e-3);
  T.translation().z() = 0.04;  // both pads above the plate: nothing hides them
  EXPECT_EQ(padsHiddenDepth(gripper, plate, camera, T, 0.004), 0.0);
}

TEST(OffPartPoints, TheObjectBeyondTheGapFromThePartAndTheDistanceToIt) {
  std::vector<Eigen::Vector3d> P, Pt;
  for (int i = 0; i <= 20; ++i) P.emplace_back(0.005 * i, 0, 0);  // a 10 cm rod, x = 0 .. 0.1
  for (int i = 0; i <= 6; ++i) Pt.emplace_back(0.005 * i, 0, 0);  // its first 3 cm is the part
  const std::vector<Eigen::Vector3d> rest = offPartPoints(P, Pt, 0.004);
  ASSERT_EQ(rest.size(), 14u);  // x = 0.035 .. 0.1: 0.035 is 5 mm from the part's last point
  EXPECT_NEAR(rest.front().x(), 0.035, 1e-12);
  const std::vector<Eigen::Vector3d> on = onPartPoints(P, Pt, 0.004);  // the complement, in P's order
  ASSERT_EQ(on.size(), 7u);
  EXPECT_NEAR(on.back().x(), 0.03, 1e-12);
  EXPECT_NEAR(nearestDistance(rest, Eigen::Vector3d(0.01, 0.0, 0.0)), 0.025, 1e-12);
  EXPECT_TRUE(std::isinf(nearestDistance({}, Eigen::Vector3d::Zero())));
}
