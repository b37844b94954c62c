// The committed demo scenes (demo/mug, demo/pot) end to end: the README's
// commands, judged against each scene's ground truth as the benchmarks judge
// it (the grasp centre's nearest surface point within 20 mm and on the wanted
// part; the open gripper clear of the target's mesh, FCL).
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>

#include "support/support.hpp"
#include "unidiff/collision/gripper_collision_model.hpp"
#include "unidiff/collision/mesh_collider.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/robot/gripper.hpp"
#include "unidiff/sim/scene_truth.hpp"

using namespace unidiff;
using namespace unidiff::test;

namespace {

/// What a grasp of the plan hits on the target's ground-truth mesh.
struct Judged {
  std::string part;       ///< the part of the surface point nearest the grasp centre
  double distance = 0;    ///< m, from the centre to that point
  bool collision_free = false;
};

class DemoScene {
 public:
  explicit DemoScene(const std::string& name)
      : dir_(sourceDir() / "demo" / name), truth_(loadSceneTruth(dir_)), gripper_(GripperModel::loadDefault()) {
    const Json gt = readJsonFile(dir_ / "gt" / "gt.json");
    for (const Json& o : gt.at("objects")) {
      if (o.at("role") == "target") part_names_ = o.at("part_names").get<std::vector<std::string>>();
    }
  }
  const std::filesystem::path& dir() const { return dir_; }

  Judged judge(const Json& grasp) const {
    const LabelledMesh& mesh = truth_.objects[truth_.target].mesh;
    const Isometry3 T = toIsometry(requireMatrix4(grasp, "T_base_grasp", "result"), "T_base_grasp");
    const Eigen::Vector3d centre = T * gripper_.graspCentre();
    const SurfacePoints surface = sampleSurface(mesh, 0.001, 20000, 200000, 0);
    Judged j;
    j.distance = 1e9;
    for (std::size_t i = 0; i < surface.size(); ++i) {
      const double d = (surface.point(i) - centre).norm();
      if (d < j.distance) {
        j.distance = d;
        j.part = part_names_.at(static_cast<std::size_t>(surface.label(i)));
      }
    }
    const MeshCollider collider(GripperCollisionModel(gripper_), mesh.vertices, mesh.triangles);
    j.collision_free = !collider.collides(T, grasp.at("open_width").get<double>());
    return j;
  }

 private:
  std::filesystem::path dir_;
  SceneTruth truth_;
  GripperModel gripper_;
  std::vector<std::string> part_names_;
};

Json plan(const DemoScene& scene, const TempDir& out, std::vector<std::string> args) {
  args.insert(args.end(), {"--out", (out / "result.json").string(), "--quiet"});
  const RunResult r = runProgram(UNIDIFF_GRASP_EXE, args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const Json res = readJsonFile(out / "result.json");
  EXPECT_EQ(res.at("status"), "ok") << res.dump();
  (void)scene;
  return res;
}

}  // namespace

TEST(Demo, TheMainJobPutsACollisionFreeGraspOnTheMugsHandle) {
  const DemoScene mug("mug");
  TempDir out;
  const Json res = plan(mug, out, {"--task", (mug.dir() / "task.json").string(), "--render", (out / "r.png").string()});
  ASSERT_EQ(res.at("grasps").size(), 1u);
  const Judged j = mug.judge(res.at("grasps")[0]);
  std::printf("demo mug: centre %.1f mm from the %s, %s\n", 1e3 * j.distance, j.part.c_str(),
              j.collision_free ? "collision-free" : "colliding");
  EXPECT_EQ(j.part, "handle");
  EXPECT_LE(j.distance, 0.02);
  EXPECT_TRUE(j.collision_free);
  EXPECT_TRUE(std::filesystem::is_regular_file(out / "r.png"));
}

TEST(Demo, TheDesignCardsTwoFlagsFindTheHandleWithTheRigCamera) {
  const DemoScene mug("mug");
  TempDir out;
  const Json res = plan(mug, out,
                        {"--scene", (mug.dir() / "depth.png").string(), "--depth-unit", "0.0001", "--mask",
                         (mug.dir() / "part_mask.png").string()});
  ASSERT_EQ(res.at("grasps").size(), 1u);
  EXPECT_EQ(res.at("grounding").at("camera"), "rig");
  const Judged j = mug.judge(res.at("grasps")[0]);
  std::printf("demo mug, two flags: centre %.1f mm from the %s\n", 1e3 * j.distance, j.part.c_str());
  EXPECT_EQ(j.part, "handle");
  EXPECT_LE(j.distance, 0.02);
}

TEST(Demo, ThePotGetsOneArmOnEachHandleLeftOnTheLeft) {
  const DemoScene pot("pot");
  TempDir out;
  const Json res = plan(pot, out,
                        {"--task", (pot.dir() / "task.json").string(), "--samples-json", (out / "samples.json").string()});
  ASSERT_EQ(res.at("grasps").size(), 2u);
  // Each region's samples say how far they got: the result's funnel counts, sample by sample.
  std::map<std::pair<int, std::string>, int> fates;
  const Json samples = readJsonFile(out / "samples.json");
  for (const Json& s : samples.at("samples")) ++fates[{s.at("region").get<int>(), s.at("fate").get<std::string>()}];
  const Json& n = res.at("candidates");
  for (int region = 0; region < 2; ++region) {
    const std::string side = region == 0 ? "left." : "right.";
    auto count = [&](const char* fate) { return fates[{region, fate}]; };
    EXPECT_EQ(count("chosen"), 1);
    EXPECT_EQ(count("reachable") + count("chosen"), n.at(side + "reachable").get<int>());
    EXPECT_EQ(count("above_energy_threshold"), n.at(side + "squeezed").get<int>() - n.at(side + "energy_ok").get<int>());
    EXPECT_EQ(count("unreachable"), n.at(side + "ik_tried").get<int>() - n.at(side + "reachable").get<int>());
  }
  const char* wanted[2] = {"handle_left", "handle_right"};
  for (int k = 0; k < 2; ++k) {
    const Json& g = res.at("grasps")[k];
    EXPECT_EQ(g.at("arm"), k == 0 ? "left" : "right");
    const Judged j = pot.judge(g);
    std::printf("demo pot, %s arm: centre %.1f mm from the %s, %s\n", g.at("arm").get<std::string>().c_str(),
                1e3 * j.distance, j.part.c_str(), j.collision_free ? "collision-free" : "colliding");
    EXPECT_EQ(j.part, wanted[k]);
    EXPECT_LE(j.distance, 0.02);
    EXPECT_TRUE(j.collision_free);
  }
}
