// The grasp energy runtime: the weights file, parity with the torch model on
// the shipped weights and on a small untrained model that reads normals (the
// other input path, tests/data/energy_normals_test.bin), the pose gradient
// against finite differences on SE(3), determinism, invariance, and no heap
// allocation once warm.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <map>
#include <new>
#include <random>

#include <Eigen/Geometry>

#include "support/support.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/energy/energy_cloud.hpp"
#include "unidiff/energy/energy_weights.hpp"
#include "unidiff/energy/grasp_energy.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/robot/gripper.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

// Counts every operator new of the process, to show the hot loop allocates nothing.
namespace {
std::atomic<long> g_allocations{0};
}
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

using namespace unidiff;
using namespace unidiff::test;

namespace {

struct Fixture {
  EnergyCloud cloud;
  std::vector<GraspPose> poses;
  std::vector<float> k, energy;
  std::vector<PoseTangent> gradient;
  Cloud raw;
  Eigen::Matrix3Xf prepared;
};

Eigen::Matrix3Xf columns(const Json& rows) {
  Eigen::Matrix3Xf m(3, static_cast<long>(rows.size()));
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (int a = 0; a < 3; ++a) m(a, static_cast<long>(i)) = rows[i][static_cast<std::size_t>(a)].get<float>();
  return m;
}

Fixture readFixture(const std::filesystem::path& file) {
  const Json j = readJsonFile(file);
  Fixture x;
  // The torch model's normals where it reads them: the parity is of the energy; CloudNormals.* checks the
  // normals themselves.
  const bool normals = j.value("normal_neighbours", 0) > 0;
  x.cloud = normals ? EnergyCloud(columns(j["cloud"]), columns(j["normals"])) : EnergyCloud(columns(j["cloud"]));
  for (std::size_t i = 0; i < j["t"].size(); ++i) {
    GraspPose H;
    for (int r = 0; r < 3; ++r) {
      H.t[r] = j["t"][i][static_cast<std::size_t>(r)].get<float>();
      for (int c = 0; c < 3; ++c) H.R(r, c) = j["R"][i][static_cast<std::size_t>(r)][static_cast<std::size_t>(c)].get<float>();
    }
    x.poses.push_back(H);
    x.k.push_back(j["k"][i].get<float>());
    x.energy.push_back(j["energy"][i].get<float>());
    PoseTangent g;
    for (int a = 0; a < 6; ++a) g[a] = j["gradient"][i][static_cast<std::size_t>(a)].get<float>();
    x.gradient.push_back(g);
  }
  for (const Json& p : j["raw_cloud_m"]) x.raw.push_back(pcl::PointXYZ(p[0].get<float>(), p[1].get<float>(), p[2].get<float>()));
  x.prepared = columns(j["prepared"]);
  return x;
}

/// A weights file and the parity fixture export wrote with it.
struct Model {
  std::filesystem::path weights, fixture;
};
void PrintTo(const Model& m, std::ostream* os) { *os << m.weights.filename().string(); }
const Model kShipped{defaultEnergyWeightsPath(), dataDir() / "energy_parity.json"};
const Model kNormals{dataDir() / "energy_normals_test.bin", dataDir() / "energy_normals_test_parity.json"};

const Fixture& fixture(const Model& m = kShipped) {
  static std::map<std::string, Fixture> cache;
  auto it = cache.find(m.fixture.string());
  if (it == cache.end()) it = cache.emplace(m.fixture.string(), readFixture(m.fixture)).first;
  return it->second;
}

const GraspEnergy& energy(const Model& m = kShipped) {
  static std::map<std::string, GraspEnergy> cache;
  auto it = cache.find(m.weights.string());
  if (it == cache.end()) {
    it = cache.emplace(m.weights.string(), GraspEnergy(loadEnergyWeights(m.weights, GripperModel::loadDefault().name())))
             .first;
  }
  return it->second;
}

const GraspEnergy& shipped() { return energy(kShipped); }

/// The model tests run on both input paths: the shipped weights and the small model that reads normals.
class EachModel : public ::testing::TestWithParam<Model> {
 protected:
  const Fixture& f() const { return fixture(GetParam()); }
  const GraspEnergy& model() const { return energy(GetParam()); }
};

float relErr(float a, float b) { return std::abs(a - b) / std::max(1.0f, std::abs(b)); }
float relErr(const PoseTangent& a, const PoseTangent& b) { return (a - b).norm() / std::max(1.0f, b.norm()); }

}  // namespace

TEST(EnergyWeights, ShippedFileLoadsForTheDefaultGripper) {
  const EnergyWeights w = loadEnergyWeights(defaultEnergyWeightsPath(), GripperModel::loadDefault().name());
  EXPECT_EQ(w.query_points.cols(), 30);
  EXPECT_GT(w.head.size(), 0u);
  EXPECT_NEAR(w.info.scale_m, 0.1, 1e-12);
  EXPECT_TRUE(w.info.provenance.contains("steps"));
}

TEST(EnergyWeights, BadFilesAreClearErrors) {
  TempDir dir;
  std::ifstream in(defaultEnergyWeightsPath(), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  auto write = [&](const std::string& name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return dir / name;
  };
  auto message = [](const std::filesystem::path& f, const std::string& gripper = "") {
    try {
      loadEnergyWeights(f, gripper);
    } catch (const InputError& e) {
      EXPECT_EQ(e.input(), f.string());
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir / "missing.bin").find("cannot open"), std::string::npos);
  EXPECT_NE(message(write("magic.bin", "GARBAGE!" + bytes.substr(8))).find("magic"), std::string::npos);
  EXPECT_NE(message(write("short.bin", bytes.substr(0, bytes.size() - 100))).find("truncated"), std::string::npos);
  EXPECT_NE(message(write("header.bin", bytes.substr(0, 40))).find("truncated"), std::string::npos);
  std::string flipped = bytes;
  flipped[flipped.size() - 7] = static_cast<char>(flipped[flipped.size() - 7] ^ 0x55);
  EXPECT_NE(message(write("flip.bin", flipped)).find("checksum"), std::string::npos);
  EXPECT_NE(message(defaultEnergyWeightsPath(), "some_other_gripper").find("trained for gripper"), std::string::npos);
}

TEST(EnergyWeights, RotationScaleIsReadFromTheHeaderAndIsOneWhereItIsMissing) {
  TempDir dir;
  std::ifstream in(defaultEnergyWeightsPath(), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::uint32_t header_len = 0;
  std::memcpy(&header_len, bytes.data() + 8, 4);
  const Json header = Json::parse(bytes.substr(12, header_len));
  auto with_model = [&](const std::string& name, const std::function<void(Json&)>& edit) {
    Json h = header;
    edit(h["model"]);
    const std::string text = h.dump();
    const std::uint32_t n = static_cast<std::uint32_t>(text.size());
    std::string out = bytes.substr(0, 8) + std::string(reinterpret_cast<const char*>(&n), 4) + text +
                      bytes.substr(12 + header_len);
    std::ofstream(dir / name, std::ios::binary) << out;
    return dir / name;
  };
  EXPECT_FLOAT_EQ(loadEnergyWeights(with_model("three.bin", [](Json& m) { m["rotation_scale"] = 3.0; })).info.rotation_scale,
                  3.0f);
  EXPECT_FLOAT_EQ(loadEnergyWeights(with_model("none.bin", [](Json& m) { m.erase("rotation_scale"); })).info.rotation_scale,
                  1.0f);
  const auto negative = with_model("negative.bin", [](Json& m) { m["rotation_scale"] = -1.0; });
  try {
    loadEnergyWeights(negative);
    ADD_FAILURE() << "a negative rotation scale was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range"), std::string::npos) << e.what();
  }
}

TEST(EnergyCloud, PreparedLikeTraining) {
  const Fixture& f = fixture();
  const EnergyModelInfo& info = shipped().info();
  const Normalisation n = Normalisation::fromObject(f.raw, info.scale_m);
  const EnergyCloud c = EnergyCloud::prepare(f.raw, n, info);
  ASSERT_EQ(c.size(), f.prepared.cols());
  EXPECT_LT((c.points() - f.prepared).cwiseAbs().maxCoeff(), 1e-5f);
}

TEST_P(EachModel, MatchesTorch) {
  const Fixture& f = this->f();
  std::vector<float> e;
  std::vector<PoseTangent> g;
  model().evaluate(f.cloud, f.poses, f.k, e, &g);
  float worst_e = 0, worst_g = 0;
  for (std::size_t i = 0; i < f.poses.size(); ++i) {
    worst_e = std::max(worst_e, relErr(e[i], f.energy[i]));
    worst_g = std::max(worst_g, relErr(g[i], f.gradient[i]));
  }
  EXPECT_LE(worst_e, 1e-4f);
  EXPECT_LE(worst_g, 1e-4f);
  std::vector<float> e_only;
  model().evaluate(f.cloud, f.poses, f.k, e_only, nullptr);
  EXPECT_EQ(e_only, e);  // the gradient pass does not change the energy
}

TEST_P(EachModel, GradientMatchesFiniteDifferencesOnTheManifold) {
  const Fixture& f = this->f();
  const GraspEnergy& model = this->model();
  std::vector<float> e0;
  std::vector<PoseTangent> g;
  model.evaluate(f.cloud, f.poses, f.k, e0, &g);
  const float h = 1e-3f;
  int good = 0;
  for (std::size_t i = 0; i < f.poses.size(); ++i) {
    std::vector<GraspPose> probes;
    for (int a = 0; a < 6; ++a) {
      for (float sgn : {1.0f, -1.0f}) {
        PoseTangent phi = PoseTangent::Zero();
        phi[a] = sgn * h;
        probes.push_back(applyTangent(f.poses[i], phi));
      }
    }
    std::vector<float> ep;
    model.evaluate(f.cloud, probes, f.k[i], ep, nullptr);
    PoseTangent fd;
    for (int a = 0; a < 6; ++a) fd[a] = (ep[static_cast<std::size_t>(2 * a)] - ep[static_cast<std::size_t>(2 * a + 1)]) / (2 * h);
    const float err = (fd - g[i]).norm() / std::max(1e-2f * (1.0f + std::abs(e0[i])), g[i].norm());
    if (err < 2e-2f) ++good;
    if (std::getenv("UNIDIFF_DEBUG_FD")) std::printf("%zu k %.2f E %.4g err %.3g\n", i, f.k[i], e0[i], err);
  }
  // Neighbour sets switch between probes now and then (a kink, not a jump): allow a few.
  EXPECT_GE(good, static_cast<int>(0.95 * static_cast<double>(f.poses.size()))) << good << " of " << f.poses.size();
}

TEST_P(EachModel, DeterministicAndIndependentOfThreadCount) {
  const Fixture& f = this->f();
  std::vector<float> a, b;
  std::vector<PoseTangent> ga, gb;
  model().evaluate(f.cloud, f.poses, f.k, a, &ga);
  model().evaluate(f.cloud, f.poses, f.k, b, &gb);
  EXPECT_EQ(a, b);
#ifdef _OPENMP
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  std::vector<float> c;
  std::vector<PoseTangent> gc;
  model().evaluate(f.cloud, f.poses, f.k, c, &gc);
  omp_set_num_threads(threads);
  EXPECT_EQ(a, c);
  for (std::size_t i = 0; i < ga.size(); ++i) EXPECT_EQ(ga[i], gc[i]);
#endif
}

TEST_P(EachModel, InvariantToRigidMotionsOfCloudAndGraspTogether) {
  const Fixture& f = this->f();
  const Eigen::Matrix3f Rm = Eigen::AngleAxisf(1.1f, Eigen::Vector3f(0.3f, -0.5f, 0.8f).normalized()).toRotationMatrix();
  const Eigen::Vector3f tm(0.4f, -0.2f, 0.7f);
  Eigen::Matrix3Xf moved = Rm * f.cloud.points();
  moved.colwise() += tm;
  std::vector<GraspPose> poses = f.poses;
  for (GraspPose& H : poses) {
    H.R = Rm * H.R;
    H.t = Rm * H.t + tm;
  }
  std::vector<float> a, b;
  model().evaluate(f.cloud, f.poses, f.k, a, nullptr);
  model().evaluate(EnergyCloud(moved, model().info().normal_neighbours), poses, f.k, b, nullptr);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_LE(relErr(b[i], a[i]), 1e-4f) << i;
}

// Each query searches only the points near the gripper (one pass over the
// cloud per pose picks them). Points just inside the radius of the queries
// farthest out (fingertip, palm corners), on the side away from the others,
// must all be found: the neighbour count is the one a search of the whole
// cloud gives, here done by brute force in double.
TEST(GraspEnergy, NeighboursFarthestFromTheGripperCentreAreFound) {
  GraspEnergy model(shipped().weights());
  const Eigen::Matrix3Xf& g = model.weights().query_points;
  const float r = model.info().radius;
  const long K = model.info().neighbours;
  const Eigen::Vector3f centre = g.rowwise().mean();
  GraspPose H;
  H.R = Eigen::AngleAxisf(0.7f, Eigen::Vector3f(0.2f, 1.0f, -0.4f).normalized()).toRotationMatrix();
  H.t = Eigen::Vector3f(0.3f, -0.1f, 0.5f);
  std::mt19937 rng(7);
  std::normal_distribution<float> jitter(0.0f, 0.3f);
  std::vector<Eigen::Vector3f> points;
  for (long i = 0; i < g.cols(); ++i) {
    const Eigen::Vector3f out = (g.col(i) - centre).normalized();
    for (int n = 0; n < 3; ++n) {
      const Eigen::Vector3f dir = (out + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng))).normalized();
      points.push_back(H.R * (g.col(i) + 0.97f * r * (dir.dot(out) > 0 ? dir : out)) + H.t);
    }
  }
  for (int n = 0; n < 400; ++n) points.push_back(H.t + Eigen::Vector3f(4.0f + 0.01f * static_cast<float>(n), -3.0f, 2.0f));  // far away
  Eigen::Matrix3Xf cloud(3, static_cast<long>(points.size()));
  for (std::size_t j = 0; j < points.size(); ++j) cloud.col(static_cast<long>(j)) = points[j];

  long expected = 0, farthest_out = 0;
  for (long i = 0; i < g.cols(); ++i) {
    const Eigen::Vector3d q = (H.R * g.col(i) + H.t).cast<double>();
    long n = 0;
    for (const Eigen::Vector3f& p : points) n += (p.cast<double>() - q).squaredNorm() < double(r) * r;
    expected += std::min(n, K);
    farthest_out = std::max(farthest_out, n);
  }
  ASSERT_GE(farthest_out, 3);
  std::vector<float> e;
  model.evaluate(EnergyCloud(cloud), {H}, 0.0f, e, nullptr);
  EXPECT_EQ(model.neighbourColumns(), expected);
}

TEST(GraspEnergy, FarFromTheCloudIsExpensiveAndTheScorePullsBack) {
  const Fixture& f = fixture();
  const Eigen::Vector3f mean = f.cloud.points().rowwise().mean();
  std::vector<GraspPose> poses(3);
  for (std::size_t i = 0; i < poses.size(); ++i) poses[i].t = mean + Eigen::Vector3f(2.0f + static_cast<float>(i), 0.5f, -1.0f);
  std::vector<float> e;
  std::vector<PoseTangent> g;
  shipped().evaluate(f.cloud, poses, 0.5f, e, &g);
  for (std::size_t i = 0; i < poses.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(e[i], e[i - 1]);
    }
    const Eigen::Vector3f descent = -g[i].head<3>();
    const Eigen::Vector3f towards = (mean - poses[i].t).normalized();
    EXPECT_GT(descent.normalized().dot(towards), 0.8f);
  }
}

TEST_P(EachModel, NoHeapAllocationOnceWarm) {
  const Fixture& f = this->f();
  const GraspEnergy& model = this->model();  // the lookups build strings
  std::vector<float> e;
  std::vector<PoseTangent> g;
  model.evaluate(f.cloud, f.poses, f.k, e, &g);  // warm: workspaces and outputs sized
  const long before = g_allocations.load();
  model.evaluate(f.cloud, f.poses, 0.3f, e, &g);
  // The single-k overload builds one vector of noise levels; nothing else may allocate.
  EXPECT_LE(g_allocations.load() - before, 1);
}

INSTANTIATE_TEST_SUITE_P(GraspEnergy, EachModel, ::testing::Values(kShipped, kNormals),
                         [](const ::testing::TestParamInfo<Model>& p) { return p.index == 0 ? "Shipped" : "Normals"; });

TEST(CloudNormals, AreThePlanesNormalAndAgreeWithTorch) {
  Eigen::Matrix3Xf plane(3, 400);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const Eigen::Matrix3f tilt = Eigen::AngleAxisf(0.6f, Eigen::Vector3f(0.5f, -0.3f, 0.2f).normalized()).toRotationMatrix();
  for (long i = 0; i < plane.cols(); ++i) plane.col(i) = tilt * Eigen::Vector3f(u(rng), u(rng), 0.0f);
  const Eigen::Matrix3Xf n = cloudNormals(plane, 8);
  EXPECT_GT((tilt.col(2).transpose() * n).cwiseAbs().minCoeff(), 0.999f);
  EXPECT_TRUE(cloudNormals(plane.leftCols(2), 8).isZero());  // too few points: none

  // The fixture's cloud: the same normals as torch's (as n n^T, the sign is arbitrary) but for a few points
  // whose neighbourhood has no clear least-variance axis.
  const Json j = readJsonFile(kNormals.fixture);
  const Eigen::Matrix3Xf torch_n = columns(j["normals"]);
  const Eigen::Matrix3Xf ours = cloudNormals(fixture(kNormals).cloud.points(), j["normal_neighbours"].get<int>());
  long same = 0;
  for (long i = 0; i < ours.cols(); ++i) {
    const Eigen::Matrix3f a = ours.col(i) * ours.col(i).transpose(), b = torch_n.col(i) * torch_n.col(i).transpose();
    same += (a - b).cwiseAbs().maxCoeff() < 1e-4f;
  }
  EXPECT_GE(same, static_cast<long>(0.99 * static_cast<double>(ours.cols()))) << same << " of " << ours.cols();
}

TEST(GraspEnergy, AModelThatReadsNormalsRefusesACloudWithout) {
  const Fixture& f = fixture(kNormals);
  std::vector<float> e;
  EXPECT_THROW(energy(kNormals).evaluate(EnergyCloud(f.cloud.points()), f.poses, f.k, e, nullptr), std::invalid_argument);
}
