// Grounding on an analytically ray-cast scene whose truth is known exactly.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

#include "support/box_scene.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/grounding/cloud_filter.hpp"
#include "unidiff/grounding/grounding.hpp"
#include "unidiff/grounding/mask_cleanup.hpp"
#include "unidiff/grounding/object_recovery.hpp"
#include "unidiff/grounding/regions.hpp"

using namespace unidiff;
using namespace unidiff::test;

namespace {

const BoxScene& scene() {
  static const BoxScene s = makeBoxScene(false, 0.5);
  return s;
}

GroundingInputs inputsFor(const BoxScene& s, bool with_object_mask, const std::vector<int>& part_labels = {2}) {
  GroundingInputs in;
  in.scene_camera = &s.cloud;
  in.scene_name = "scene";
  in.camera = s.camera;
  in.part_masks.push_back({labelMask(s, part_labels), "part"});
  if (with_object_mask) in.object_mask = NamedMask{labelMask(s, {1, 2, 4}), "object"};
  return in;
}

/// Share of points inside any of the boxes with the given labels (grown by margin).
double shareInside(const Cloud& c, const BoxScene& s, const std::vector<int>& labels, double margin) {
  std::size_t n = 0;
  for (const auto& p : c.points) {
    for (const AxisBox& b : s.boxes) {
      if (std::find(labels.begin(), labels.end(), b.label) != labels.end() && insideBox(p.getVector3fMap(), b, margin)) {
        ++n;
        break;
      }
    }
  }
  return c.empty() ? 0.0 : static_cast<double>(n) / static_cast<double>(c.size());
}

}  // namespace

TEST(Grounding, ObjectAndPartCloudsLieOnTheirBoxesInTheBaseFrame) {
  const GroundedScene g = ground(inputsFor(scene(), true), GroundingConfig{});
  ASSERT_EQ(g.parts.size(), 1u);
  EXPECT_TRUE(g.object_from_mask);
  EXPECT_GE(g.object.size(), 200u);
  EXPECT_LE(g.object.size(), 2048u);
  EXPECT_GE(g.parts[0].size(), 50u);
  EXPECT_DOUBLE_EQ(shareInside(g.object, scene(), {1, 2}, 0.002), 1.0);
  EXPECT_DOUBLE_EQ(shareInside(g.parts[0], scene(), {2}, 0.002), 1.0);
  // The scene cloud has the table too: points at table height.
  std::size_t table = 0;
  for (const auto& p : g.scene.points) table += std::abs(p.z - scene().table_z) < 0.003 ? 1 : 0;
  EXPECT_GT(table, g.scene.size() / 3);
}

TEST(Grounding, WithoutObjectMaskRecoversTheObjectByPlaneRemovalAndClustering) {
  const GroundedScene g = ground(inputsFor(scene(), false), GroundingConfig{});
  EXPECT_FALSE(g.object_from_mask);
  // The recovered object is the body with its handle: not the table, not the distractor.
  EXPECT_GT(shareInside(g.object, scene(), {1, 2}, 0.006), 0.98);
  EXPECT_GE(g.object.size(), 200u);
  double max_y = -1;
  for (const auto& p : g.object.points) max_y = std::max(max_y, static_cast<double>(p.y));
  EXPECT_GT(max_y, 0.06);  // the handle is part of it
}

TEST(Grounding, UnorganizedCloudGivesTheSameCloudsAsTheOrganizedOne) {
  const BoxScene& s = scene();
  Cloud flat;
  for (const auto& p : s.cloud.points) {
    if (std::isfinite(p.z)) flat.push_back(p);
  }
  ASSERT_EQ(flat.height, 1u);
  GroundingInputs in = inputsFor(s, true);
  in.scene_camera = &flat;
  const GroundedScene g = ground(in, GroundingConfig{});
  EXPECT_DOUBLE_EQ(shareInside(g.parts[0], s, {2}, 0.002), 1.0);
  EXPECT_DOUBLE_EQ(shareInside(g.object, s, {1, 2}, 0.002), 1.0);
  const GroundedScene ref = ground(inputsFor(s, true), GroundingConfig{});
  EXPECT_NEAR(static_cast<double>(g.parts[0].size()), static_cast<double>(ref.parts[0].size()), 0.2 * static_cast<double>(ref.parts[0].size()));
}

TEST(Grounding, FlyingPixelsAtDepthEdgesAreDropped) {
  BoxScene s = makeBoxScene(false, 0.5);
  // Smear every object-border pixel halfway to the background, as real sensors do.
  const cv::Mat1b obj = labelMask(s, {1, 2});
  cv::Mat1b border;
  cv::morphologyEx(obj, border, cv::MORPH_GRADIENT, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3)));
  border &= obj;
  int smeared = 0;
  for (int v = 1; v < border.rows - 1; ++v) {
    for (int u = 1; u < border.cols - 1; ++u) {
      if (!border(v, u)) continue;
      auto& p = s.cloud(static_cast<std::size_t>(u), static_cast<std::size_t>(v));
      p.getVector3fMap() *= 1.08f;  // pushed 8% further along the ray
      ++smeared;
    }
  }
  ASSERT_GT(smeared, 100);
  const GroundedScene g = ground(inputsFor(s, true), GroundingConfig{});
  EXPECT_GT(shareInside(g.object, s, {1, 2}, 0.004), 0.99);
  // Without the depth-edge filter the smeared pixels survive as points off the object.
  GroundingConfig no_edge_filter;
  no_edge_filter.edge_depth_jump = 1e3;
  no_edge_filter.outlier_std_ratio = 1e3;
  const GroundedScene raw = ground(inputsFor(s, true), no_edge_filter);
  EXPECT_LT(shareInside(raw.object, s, {1, 2}, 0.004), 0.97);
}

TEST(Grounding, ThePartStaysInTheObjectCloudWhenTheObjectMasksCleanUpDropsIt) {
  // The object mask's handle is cut off from the body by a 3-pixel gap, and
  // clean-up keeps only components at least half the largest one's size: the
  // handle's component goes, as a pan handle's does when its thin root lies
  // on depth edges.
  cv::Mat1b handle = labelMask(scene(), {2}), handle_inner;
  cv::erode(handle, handle_inner, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(7, 7)));
  ASSERT_GT(cv::countNonZero(handle_inner), 20);
  GroundingInputs in = inputsFor(scene(), false);
  cv::Mat1b object = labelMask(scene(), {1});
  object |= handle_inner;
  in.object_mask = NamedMask{object, "object"};
  GroundingConfig cfg;
  cfg.min_component_fraction = 0.5;
  const GroundedScene g = ground(in, cfg);
  ASSERT_EQ(g.parts.size(), 1u);
  const double part_share = static_cast<double>(g.parts[0].size()) / static_cast<double>(g.parts[0].size() + g.object.size());
  // P holds the handle about as densely as Pt does: every Pt point has a P point nearby.
  EXPECT_GT(shareInside(g.object, scene(), {2}, 0.002), 0.3 * part_share);
  std::size_t near = 0;
  for (const auto& q : g.parts[0].points) {
    for (const auto& p : g.object.points) {
      if ((p.getVector3fMap() - q.getVector3fMap()).norm() < 0.006f) {
        ++near;
        break;
      }
    }
  }
  EXPECT_EQ(near, g.parts[0].size());
}

TEST(Grounding, BadMasksAreInputErrorsNamingTheMask) {
  const BoxScene& s = scene();
  GroundingInputs in = inputsFor(s, true);
  in.part_masks[0].mask = cv::Mat1b(s.labels.size(), static_cast<unsigned char>(0));
  try {
    ground(in, GroundingConfig{});
    FAIL() << "empty mask accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.input(), "part");
    EXPECT_NE(std::string(e.what()).find("empty"), std::string::npos);
  }
  in = inputsFor(s, true);
  in.part_masks[0].mask = cv::Mat1b(10, 10, static_cast<unsigned char>(255));
  EXPECT_THROW(ground(in, GroundingConfig{}), InputError);
  // A mask over pixels with no return only (the sky above the table).
  in = inputsFor(s, true);
  in.part_masks[0].mask.setTo(0);
  in.part_masks[0].mask(cv::Rect(0, 0, 20, 5)).setTo(255);
  try {
    ground(in, GroundingConfig{});
    FAIL() << "mask over invalid depth accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("invalid depth"), std::string::npos) << e.what();
  }
}

TEST(Grounding, VoxelDownsamplingHitsTheTargetCount) {
  const GroundedScene g = ground(inputsFor(scene(), true), GroundingConfig{});
  const Cloud dense = g.scene;
  for (int target : {100, 500, 1500}) {
    const Cloud c = voxelDownsampleToCount(dense, target);
    EXPECT_LE(static_cast<int>(c.size()), target);
    EXPECT_GE(static_cast<int>(c.size()), target / 2) << "target " << target;
  }
  // A cloud at or under the target comes back untouched.
  EXPECT_EQ(voxelDownsampleToCount(g.parts[0], 100000).size(), g.parts[0].size());
}

TEST(Grounding, TablePlaneIsFoundAtTableHeight) {
  const GroundedScene g = ground(inputsFor(scene(), true), GroundingConfig{});
  const auto plane = fitTablePlane(g.scene, GroundingConfig{});
  ASSERT_TRUE(plane.has_value());
  EXPECT_GT(plane->normal.z(), 0.999);
  EXPECT_NEAR(-plane->offset / plane->normal.z(), scene().table_z, 0.002);
}

TEST(Regions, TwoHandlesInOneMaskAreASemanticSplitLeftIsPlusY) {
  const BoxScene s = makeBoxScene(true, 0.5);
  GroundingInputs in = inputsFor(s, true, {2, 4});
  in.mode = ArmMode::Dual;
  const GroundedScene g = ground(in, GroundingConfig{});
  ASSERT_TRUE(g.regions.has_value());
  EXPECT_EQ(g.regions->split, RegionSplit::Semantic);
  EXPECT_DOUBLE_EQ(shareInside(g.regions->left, s, {2}, 0.002), 1.0);   // handle on +y
  EXPECT_DOUBLE_EQ(shareInside(g.regions->right, s, {4}, 0.002), 1.0);  // handle on -y
}

TEST(Regions, OnePartIsSplitGeometricallyAlongItsLongHorizontalAxis) {
  Cloud bar;  // a bar 40 cm along y, 4 cm along x
  for (int i = 0; i < 400; ++i) bar.push_back(pcl::PointXYZ(0.7f + 0.0001f * static_cast<float>(i % 40), -0.2f + 0.001f * static_cast<float>(i), 0.0f));
  const Regions r = geometricSplit(bar);
  EXPECT_EQ(r.split, RegionSplit::Geometric);
  EXPECT_EQ(r.left.size(), 200u);
  EXPECT_EQ(r.right.size(), 200u);
  for (const auto& p : r.left.points) EXPECT_GE(p.y, -0.0005f);
  for (const auto& p : r.right.points) EXPECT_LE(p.y, 0.0005f);
}

TEST(Regions, RandomFpsKnnRegionsAreSeededCompactAndDistinct) {
  const GroundedScene g = ground(inputsFor(scene(), true), GroundingConfig{});
  const Regions a = randomFpsKnnRegions(g.object, 64, 7);
  const Regions b = randomFpsKnnRegions(g.object, 64, 7);
  ASSERT_EQ(a.left.size(), 64u);
  ASSERT_EQ(a.right.size(), 64u);
  for (std::size_t i = 0; i < a.left.size(); ++i) EXPECT_EQ(a.left[i].getVector3fMap(), b.left[i].getVector3fMap());
  auto centroid = [](const Cloud& c) {
    Eigen::Vector3f m = Eigen::Vector3f::Zero();
    for (const auto& p : c.points) m += p.getVector3fMap();
    return Eigen::Vector3f(m / static_cast<float>(c.size()));
  };
  EXPECT_GT((centroid(a.left) - centroid(a.right)).norm(), 0.02f);
  EXPECT_GE(centroid(a.left).y(), centroid(a.right).y());
  // Different seeds pick different pairs at least sometimes.
  int differ = 0;
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    const Regions c = randomFpsKnnRegions(g.object, 64, seed);
    differ += (centroid(c.left) - centroid(a.left)).norm() > 1e-4f ? 1 : 0;
  }
  EXPECT_GE(differ, 5);
}
