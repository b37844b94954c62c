// Annealed Langevin sampling on the shipped energy: seeded, pulled onto the
// cloud, and steered onto a part by part guidance.
#include <gtest/gtest.h>

#include "support/support.hpp"
#include "unidiff/diffusion/langevin.hpp"
#include "unidiff/energy/energy_cloud.hpp"
#include "unidiff/energy/energy_weights.hpp"
#include "unidiff/energy/grasp_energy.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/robot/gripper.hpp"
#include "unidiff/selection/part_hit.hpp"

using namespace unidiff;
using namespace unidiff::test;

namespace {

const GraspEnergy& energy() {
  static const GraspEnergy e(loadEnergyWeights(defaultEnergyWeightsPath(), GripperModel::loadDefault().name()));
  return e;
}

/// The parity fixture's cloud (an ellipsoid shell with a ring beside it, normalised units).
const Eigen::Matrix3Xf& cloud() {
  static const Eigen::Matrix3Xf c = [] {
    const Json j = readJsonFile(dataDir() / "energy_parity.json");
    Eigen::Matrix3Xf m(3, static_cast<long>(j["cloud"].size()));
    for (std::size_t i = 0; i < j["cloud"].size(); ++i)
      for (int a = 0; a < 3; ++a) m(a, static_cast<long>(i)) = j["cloud"][i][static_cast<std::size_t>(a)].get<float>();
    return m;
  }();
  return c;
}

/// The ring (x > 0.47 units): the "part".
Eigen::Matrix3Xf ring() {
  std::vector<long> keep;
  for (long i = 0; i < cloud().cols(); ++i)
    if (cloud()(0, i) > 0.47f) keep.push_back(i);
  Eigen::Matrix3Xf m(3, static_cast<long>(keep.size()));
  for (std::size_t i = 0; i < keep.size(); ++i) m.col(static_cast<long>(i)) = cloud().col(keep[i]);
  return m;
}

double shareOnPart(const LangevinSamples& s, const Eigen::Matrix3Xf& part) {
  int hit = 0;
  for (const GraspPose& H : s.poses) hit += landsOnPart(energy().centre(H), cloud(), part, 0.1f) ? 1 : 0;
  return static_cast<double>(hit) / static_cast<double>(s.poses.size());
}

LangevinConfig small() {
  LangevinConfig c;
  c.samples = 48;
  c.annealed_steps = 20;
  c.refine_steps = 10;
  return c;
}

}  // namespace

TEST(Langevin, TheSeedFixesTheSamples) {
  const EnergyCloud P(cloud());
  const LangevinSamples a = sampleLangevin(energy(), P, nullptr, small(), 7);
  const LangevinSamples b = sampleLangevin(energy(), P, nullptr, small(), 7);
  const LangevinSamples c = sampleLangevin(energy(), P, nullptr, small(), 8);
  ASSERT_EQ(a.poses.size(), 48u);
  EXPECT_EQ(a.energy_object, b.energy_object);
  EXPECT_NE(a.energy_object, c.energy_object);
  EXPECT_EQ(a.evaluations, 48L * 30);
  for (const GraspPose& H : a.poses) EXPECT_LT((H.R.transpose() * H.R - Eigen::Matrix3f::Identity()).norm(), 1e-4f);
}

TEST(Langevin, SamplesEndOnTheCloudWithLowerEnergyThanTheyStarted) {
  const EnergyCloud P(cloud());
  LangevinConfig none = small();
  none.annealed_steps = 0;
  none.refine_steps = 0;
  const LangevinSamples start = sampleLangevin(energy(), P, nullptr, none, 3);
  const LangevinSamples end = sampleLangevin(energy(), P, nullptr, small(), 3);
  int near = 0;
  for (const GraspPose& H : end.poses) {
    const float d = std::sqrt((cloud().colwise() - energy().centre(H)).colwise().squaredNorm().minCoeff());
    near += d <= energy().info().far_radius ? 1 : 0;
  }
  EXPECT_GE(near, 0.9 * 48) << near;
  auto median = [](std::vector<float> v) {
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  EXPECT_LT(median(end.energy_object), median(start.energy_object));
}

TEST(Langevin, PartGuidanceSteersSamplesOntoThePart) {
  const EnergyCloud P(cloud());
  const EnergyCloud Pt(ring());
  const double free_share = shareOnPart(sampleLangevin(energy(), P, nullptr, small(), 11), ring());
  const LangevinSamples guided = sampleLangevin(energy(), P, &Pt, small(), 11);
  const double guided_share = shareOnPart(guided, ring());
  EXPECT_GE(guided_share, 0.8) << "unconstrained " << free_share;
  EXPECT_GT(guided_share, free_share + 0.2);
  EXPECT_EQ(guided.energy_part.size(), guided.poses.size());
  EXPECT_EQ(guided.evaluations, 2L * 48 * 30);
}
