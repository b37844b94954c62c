// Annealed Langevin sampling on the shipped energy: seeded, pulled onto the
// cloud, steered onto a part by part guidance, and kept out of the table by
// the support-plane barrier.
#include <gtest/gtest.h>

#include <random>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include "support/support.hpp"
#include "unidiff/diffusion/collision_guard.hpp"
#include "unidiff/diffusion/langevin.hpp"
#include "unidiff/diffusion/support_plane.hpp"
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

TEST(Langevin, RotationNoiseIsTheEnergysRotationScaleTimesTheTranslationNoise) {
  // Noise only (a vanishing step with a large noise scale): the same seed draws the same numbers, so an energy
  // trained with rotation noise twice the translation noise turns every sample twice as far and moves it as far.
  const EnergyCloud P(cloud());
  EnergyWeights w = loadEnergyWeights(defaultEnergyWeightsPath(), GripperModel::loadDefault().name());
  w.info.rotation_scale = 1.0f;
  const GraspEnergy one(w);
  w.info.rotation_scale = 2.0f;
  const GraspEnergy two(w);
  LangevinConfig cfg = small();
  cfg.annealed_steps = 1;  // one step at k = 0
  cfg.refine_steps = 0;
  cfg.step = 1e-8f;
  cfg.noise = 1e3f;  // sqrt(c) * noise = 0.1 sigma(0)
  LangevinConfig still = cfg;
  still.annealed_steps = 0;
  const LangevinSamples start = sampleLangevin(one, P, nullptr, still, 5);
  const LangevinSamples a = sampleLangevin(one, P, nullptr, cfg, 5), b = sampleLangevin(two, P, nullptr, cfg, 5);
  for (std::size_t i = 0; i < start.poses.size(); ++i) {
    const Eigen::AngleAxisf turn_a(a.poses[i].R * start.poses[i].R.transpose());
    const Eigen::AngleAxisf turn_b(b.poses[i].R * start.poses[i].R.transpose());
    ASSERT_GT(turn_a.angle(), 1e-4f);
    EXPECT_NEAR(turn_b.angle() / turn_a.angle(), 2.0f, 2e-2f) << i;
    EXPECT_GT(turn_b.axis().dot(turn_a.axis()), 0.999f) << i;
    EXPECT_LT((b.poses[i].t - a.poses[i].t).norm(), 1e-3f * (a.poses[i].t - start.poses[i].t).norm()) << i;
  }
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

namespace {

/// A flat bar, 20 x 3 x 1.5 cm, lying on the plane z = 0 (base frame,
/// metres), as a camera above sees it: its top and sides.
std::vector<Eigen::Vector3d> flatBar() {
  std::vector<Eigen::Vector3d> pts;
  for (double x = -0.10; x <= 0.10; x += 0.004) {
    for (double y = -0.015; y <= 0.015; y += 0.004) pts.emplace_back(x, y, 0.015);
    for (double z = 0.0; z <= 0.015; z += 0.004) {
      pts.emplace_back(x, -0.015, z);
      pts.emplace_back(x, 0.015, z);
    }
  }
  return pts;
}

Normalisation barNormalisation(const std::vector<Eigen::Vector3d>& pts) {
  Normalisation n;
  for (const auto& p : pts) n.centre += p;
  n.centre /= static_cast<double>(pts.size());
  n.scale = 0.1;
  return n;
}

EnergyCloud barCloud(const std::vector<Eigen::Vector3d>& pts, const Normalisation& n) {
  Eigen::Matrix3Xf m(3, static_cast<long>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) m.col(static_cast<long>(i)) = n.toUnits(pts[i]);
  return EnergyCloud(m);
}

}  // namespace

namespace {

/// The plane's violations are linear in the translation, so the translation block of its Gauss-Newton matrix is
/// its Hessian there: it must match the finite differences of the gradient. The whole matrix is symmetric and
/// positive semi-definite.
void expectGaussNewtonMatchesTheTranslationHessian(const SamplingGuard& guard, const GraspPose& H, float h,
                                                   const std::string& where) {
  PoseTangent g;
  PoseHessian gn;
  guard.evaluate(H, &g, &gn);
  EXPECT_LE((gn - gn.transpose()).cwiseAbs().maxCoeff(), 1e-3f * gn.cwiseAbs().maxCoeff()) << where;
  EXPECT_GE(Eigen::SelfAdjointEigenSolver<PoseHessian>(gn).eigenvalues().minCoeff(), -1e-3f * gn.norm()) << where;
  for (int a = 0; a < 3; ++a) {
    PoseTangent d = PoseTangent::Zero(), gp, gm;
    d[a] = h;
    guard.evaluate(applyTangent(H, d), &gp);
    guard.evaluate(applyTangent(H, -d), &gm);
    const Eigen::Vector3f fd = (gp - gm).head<3>() / (2 * h);
    for (int b = 0; b < 3; ++b)
      EXPECT_NEAR(gn(b, a), fd[b], 2e-2f * std::max(1.0f, gn.topLeftCorner<3, 3>().cwiseAbs().maxCoeff()))
          << where << " d" << b << "/dt" << a;
  }
}

}  // namespace

TEST(SupportPlane, GradientMatchesFiniteDifferencesOnTheManifold) {
  const std::vector<Eigen::Vector3d> bar = flatBar();
  const Normalisation n = barNormalisation(bar);
  SupportPlaneConfig cfg;  // the default stiffness: the finite differences of a stiffer barrier lose their digits in float
  cfg.implicit = true;     // so that it reports its Gauss-Newton matrix
  const SupportPlaneGuard guard(Eigen::Vector3d(0.1, -0.2, 1.0), 0.01, GripperModel::loadDefault(), n, cfg);
  std::mt19937_64 rng(5);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  int active = 0;
  for (int trial = 0; trial < 20; ++trial) {
    GraspPose H;
    H.R = Eigen::Quaternionf(normal(rng), normal(rng), normal(rng), normal(rng)).normalized().toRotationMatrix();
    H.t = Eigen::Vector3f(normal(rng), normal(rng), normal(rng)) * 0.3f;
    PoseTangent g;
    const float e = guard.evaluate(H, &g);
    if (e <= 0) continue;  // every point above the margin: nothing to compare
    ++active;
    for (int a = 0; a < 6; ++a) {
      const float h = 1e-3f;
      PoseTangent d = PoseTangent::Zero();
      d[a] = h;
      const float fd = (guard.evaluate(applyTangent(H, d), nullptr) - guard.evaluate(applyTangent(H, -d), nullptr)) / (2 * h);
      EXPECT_NEAR(g[a], fd, 2e-2f * std::max(1.0f, std::abs(fd))) << "trial " << trial << " axis " << a;
    }
    expectGaussNewtonMatchesTheTranslationHessian(guard, H, 1e-3f, "trial " + std::to_string(trial));
  }
  EXPECT_GE(active, 5);
}

TEST(SupportPlane, KeepsSampledGrippersOutOfTheTableUnderAFlatBar) {
  // The energy only ever saw objects alone: without the barrier almost every
  // sample on a bar lying on the table puts a finger under it, through the
  // table (1 of 48 clear on the shipped weights); with it, almost none does
  // (46 of 48), and about a quarter are grasps of the bar from above, the
  // grasp centre within 1.5 cm of it (the rest hover higher and have
  // nothing between their pads, which selection drops).
  const std::vector<Eigen::Vector3d> bar = flatBar();
  const Normalisation n = barNormalisation(bar);
  const EnergyCloud P = barCloud(bar, n);
  const SupportPlaneGuard guard(Eigen::Vector3d::UnitZ(), 0.0, GripperModel::loadDefault(), n, SupportPlaneConfig());
  struct Counts {
    int clear = 0, grasps = 0;
  };
  auto count = [&](const LangevinSamples& s) {
    Counts c;
    for (const GraspPose& H : s.poses) {
      const bool clear = guard.clearance(H) > -0.002f / 0.1f;  // no gripper point more than 2 mm down
      const float d = (P.points().colwise() - energy().centre(H)).colwise().norm().minCoeff();
      c.clear += clear;
      c.grasps += clear && d < 0.15f;
    }
    return c;
  };
  const Counts without = count(sampleLangevin(energy(), P, nullptr, small(), 21));
  const Counts with = count(sampleLangevin(energy(), P, nullptr, small(), 21, {&guard}));
  EXPECT_GE(with.clear, 40) << "without the barrier " << without.clear;
  EXPECT_LE(without.clear, 8);
  EXPECT_GE(with.grasps, 8) << "without the barrier " << without.grasps;
  EXPECT_GE(with.grasps, without.grasps + 6);
  // Stepped explicitly, a stiffer barrier overshoots: at 10^4, 46 of 48 clear, but the clipped kicks throw all
  // but 4 off the bar; stepped implicitly (SupportPlaneConfig::implicit) 47 are clear and 21 grasp it.
  SupportPlaneConfig stiff;
  stiff.weight = 10000.0f;
  const SupportPlaneGuard explicit_stiff(Eigen::Vector3d::UnitZ(), 0.0, GripperModel::loadDefault(), n, stiff);
  stiff.implicit = true;
  const SupportPlaneGuard implicit_stiff(Eigen::Vector3d::UnitZ(), 0.0, GripperModel::loadDefault(), n, stiff);
  const Counts bounced = count(sampleLangevin(energy(), P, nullptr, small(), 21, {&explicit_stiff}));
  const Counts held = count(sampleLangevin(energy(), P, nullptr, small(), 21, {&implicit_stiff}));
  EXPECT_GE(held.clear, 44);
  EXPECT_GE(held.grasps, bounced.grasps + 8) << "explicit " << bounced.grasps << ", implicit " << held.grasps;
}

namespace {

/// The parity cloud in metres (normalised units of 0.1 m about the origin) and that normalisation.
std::vector<Eigen::Vector3d> cloudMetres() {
  std::vector<Eigen::Vector3d> out;
  for (long i = 0; i < cloud().cols(); ++i) out.push_back(cloud().col(i).cast<double>() * 0.1);
  return out;
}

Normalisation unitNormalisation() {
  Normalisation n;
  n.scale = 0.1;
  return n;
}

}  // namespace

TEST(CollisionGuard, GradientMatchesFiniteDifferencesOnTheManifold) {
  const CollisionGuard guard(cloudMetres(), GripperModel::loadDefault(), unitNormalisation(), CollisionGuardConfig());
  std::mt19937_64 rng(9);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::uniform_int_distribution<long> pick(0, cloud().cols() - 1);
  int active = 0, kinks = 0;
  for (int trial = 0; trial < 40; ++trial) {
    GraspPose H;
    H.R = Eigen::Quaternionf(normal(rng), normal(rng), normal(rng), normal(rng)).normalized().toRotationMatrix();
    // The grasp centre near a cloud point, so that some points are inside a box.
    H.t = cloud().col(pick(rng)) + 0.1f * Eigen::Vector3f(normal(rng), normal(rng), normal(rng)) -
          H.R * energy().weights().grasp_centre;
    PoseTangent g;
    const float e = guard.evaluate(H, &g);
    if (e <= 0) continue;
    ++active;
    // B is smooth except where a point crosses a box face or has two nearest
    // faces; a pose where halving the step changes the difference quotient is at such a kink.
    auto fd = [&](int a, float h) {
      PoseTangent d = PoseTangent::Zero();
      d[a] = h;
      return (guard.evaluate(applyTangent(H, d), nullptr) - guard.evaluate(applyTangent(H, -d), nullptr)) / (2 * h);
    };
    bool smooth = true;
    for (int a = 0; a < 6; ++a) smooth = smooth && std::abs(fd(a, 2e-4f) - fd(a, 1e-4f)) < 1e-2f * std::max(1.0f, std::abs(fd(a, 1e-4f)));
    if (!smooth) {
      ++kinks;
      continue;
    }
    for (int a = 0; a < 6; ++a) {
      EXPECT_NEAR(g[a], fd(a, 1e-4f), 3e-2f * std::max(1.0f, std::abs(fd(a, 1e-4f)))) << "trial " << trial << " axis " << a;
    }
  }
  EXPECT_GE(active - kinks, 10) << kinks << " of " << active << " poses at a kink";
}

TEST(CollisionGuard, FindsEveryPointInsideABoxThroughItsGrid) {
  // The guard looks points up in a grid of cells; here every point is tested
  // against every box of the open gripper, on poses all over the cloud and
  // points out to 0.4 m around it (grid edges included).
  const GripperModel gripper = GripperModel::loadDefault();
  const CollisionGuardConfig cfg;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::vector<Eigen::Vector3d> points = cloudMetres();
  for (int i = 0; i < 3000; ++i) points.emplace_back(0.15 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
  const CollisionGuard guard(points, gripper, unitNormalisation(), cfg);
  int inside_total = 0;
  for (int trial = 0; trial < 60; ++trial) {
    GraspPose H;
    H.R = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized().toRotationMatrix().cast<float>();
    H.t = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).cast<float>();  // normalised units (0.1 m)
    const double scale = unitNormalisation().scale;
    int expected = 0;
    double energy = 0;  // weight / 2 * depth^2 per point and box, depth to the nearest face in normalised units
    for (const GripperBox& b : gripper.boxes()) {
      const Isometry3 T = gripper.T_grasp_box(b, gripper.widthMax());
      const Eigen::Vector3d half = b.size / 2 + Eigen::Vector3d::Constant(cfg.margin_m);
      for (const auto& p : points) {
        const Eigen::Vector3d local = T.inverse() * (H.R.cast<double>().transpose() * (p - scale * H.t.cast<double>()));
        const Eigen::Vector3d slack = half - local.cwiseAbs();
        if ((slack.array() <= 0).any()) continue;
        ++expected;
        energy += 0.5 * cfg.weight * std::pow(slack.minCoeff() / scale, 2);
      }
    }
    EXPECT_EQ(guard.pointsInside(H), expected) << "trial " << trial;
    EXPECT_NEAR(guard.evaluate(H, nullptr), energy, 1e-3 * std::max(1.0, energy)) << "trial " << trial;
    inside_total += expected;
  }
  EXPECT_GT(inside_total, 500);  // the poses do put points inside boxes
}

TEST(CollisionGuard, MovesSamplesOffTheCloudWithoutLosingTheObject) {
  // On the parity cloud (an ellipsoid shell and a ring), plain sampling on
  // the shipped weights leaves four grippers in five holding cloud points in
  // a box; with the barrier more than twice as many hold none, and those
  // still have the cloud between their pads (centre within the far-field
  // radius).
  const EnergyCloud P(cloud());
  const CollisionGuard guard(cloudMetres(), GripperModel::loadDefault(), unitNormalisation(), CollisionGuardConfig());
  struct Counts {
    int clear = 0, grasps = 0;
  };
  auto count = [&](const LangevinSamples& s) {
    Counts c;
    for (const GraspPose& H : s.poses) {
      const bool clear = guard.pointsInside(H) == 0;
      const float d = (cloud().colwise() - energy().centre(H)).colwise().norm().minCoeff();
      c.clear += clear;
      c.grasps += clear && d <= energy().info().far_radius;
    }
    return c;
  };
  // Pooled over two seeds of 96 samples: measured 38 of 192 clear without
  // the barrier, 90 with it (the share of clear grippers 0.20 -> 0.47; per
  // seed of 96, the gain was 17 to 31 over seeds 31-40). Floor: a gain of 0.15.
  LangevinConfig cfg = small();
  cfg.samples = 96;
  Counts without, with;
  for (const std::uint64_t seed : {31u, 32u}) {
    const Counts a = count(sampleLangevin(energy(), P, nullptr, cfg, seed));
    const Counts b = count(sampleLangevin(energy(), P, nullptr, cfg, seed, {&guard}));
    without.clear += a.clear, without.grasps += a.grasps, with.clear += b.clear, with.grasps += b.grasps;
  }
  const int gain = static_cast<int>(0.15 * 2 * cfg.samples);
  EXPECT_GE(with.clear, without.clear + gain) << "without " << without.clear << ", with " << with.clear;
  EXPECT_GE(with.grasps, without.grasps + gain) << "without " << without.grasps << ", with " << with.grasps;
  // Off above k_max: a guard that never acts changes nothing.
  CollisionGuardConfig never;
  never.k_max = -1.0f;
  const CollisionGuard idle(cloudMetres(), GripperModel::loadDefault(), unitNormalisation(), never);
  EXPECT_EQ(sampleLangevin(energy(), P, nullptr, small(), 31, {&idle}).energy_object,
            sampleLangevin(energy(), P, nullptr, small(), 31).energy_object);
}
