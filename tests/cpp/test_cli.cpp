// The unidiff_grasp command-line contract: flags, task.json, and bad input.
// Every bad input gives a non-zero exit, one line on stderr naming the input
// and what is wrong, and no output file.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>

#include <opencv2/imgcodecs.hpp>

#include "support/box_scene.hpp"
#include "support/support.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/io/scene_cloud.hpp"
#include "unidiff/selection/dual_arm.hpp"

using namespace unidiff;
using namespace unidiff::test;

namespace {

const BoxScene& halfScene() {
  static const BoxScene s = makeBoxScene(true, 0.5);
  return s;
}

Json taskJson(const BoxScene& s) {
  return Json{{"type", "unidiffgrasp.task"},
              {"version", 1},
              {"id", "t1"},
              {"instruction", "hand me the mug"},
              {"object", "mug"},
              {"parts", {"handle"}},
              {"mode", "single"},
              {"scene", "scene.ply"},
              {"object_mask", "object_mask.png"},
              {"part_masks", {"part_mask.png"}},
              {"camera", cameraToJson(s.camera)}};
}

/// Every diffusion sample of every batch drawn (--diffusion.samples 128 each)
/// before selection in `samples` (--samples-json): a rigid pose, a finite
/// energy, and as many at each stage of the funnel as `res` counts.
void expectFunnelOfEverySample(const Json& res, const Json& samples) {
  const Json& n = res["candidates"];
  const int rounds = n["rounds"].get<int>();
  EXPECT_EQ(samples["type"], "unidiffgrasp.samples");
  ASSERT_EQ(samples["samples"].size(), 128u * rounds);
  EXPECT_EQ(n["samples"].get<int>(), 128 * rounds);
  int on_part = 0;
  std::map<std::string, int> fates;  // how far each sample got: the funnel's counts, sample by sample
  for (const Json& sample : samples["samples"]) {
    const Eigen::Matrix4d T = requireMatrix4(sample, "T_base_grasp", "samples.json");
    EXPECT_LT((T.topLeftCorner<3, 3>().transpose() * T.topLeftCorner<3, 3>() - Eigen::Matrix3d::Identity()).norm(), 1e-6);
    EXPECT_TRUE(std::isfinite(sample["energy"].get<double>()));
    on_part += sample["on_part"].get<bool>();
    ++fates[sample["fate"].get<std::string>()];
    if (sample["fate"] == "unreachable") {
      EXPECT_FALSE(sample["why"].get<std::string>().empty());
    }
  }
  EXPECT_EQ(on_part, n["on_part"].get<int>());
  EXPECT_EQ(fates["off_target"], 128 * rounds - n["on_part"].get<int>());
  EXPECT_EQ(fates["nothing_to_squeeze"], n["on_part"].get<int>() - n["on_part_squeezed"].get<int>());
  EXPECT_EQ(fates["collides"] + fates["collides_on_approach"],
            n["on_part_squeezed"].get<int>() - n["collision_free"].get<int>());
  EXPECT_EQ(fates["chosen"], n["chosen"].get<int>());
  // Reachable: a later batch's grasp passed over for the first batch's (at most one, and only then).
  EXPECT_LE(fates["reachable"], rounds > 1 ? 1 : 0);
  EXPECT_EQ(fates["unreachable"] + fates["reachable"], n["ik_tried"].get<int>() - n["chosen"].get<int>());
  EXPECT_EQ(fates["ik_not_tried"], n["collision_free"].get<int>() - n["ik_tried"].get<int>());
  EXPECT_EQ(fates.count("above_energy_threshold"), 0u);  // a dual-arm stage
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    writeBoxScene(halfScene(), dir.path());
    writeJsonFileAtomic(dir / "task.json", taskJson(halfScene()));
  }
  RunResult grasp(std::vector<std::string> args) {
    args.push_back("--out");
    args.push_back((dir / "result.json").string());
    return runProgram(UNIDIFF_GRASP_EXE, args);
  }
  /// The failure contract: non-zero, one stderr line that names `input` and says `what`.
  void expectInputError(const RunResult& r, const std::string& input, const std::string& what) {
    EXPECT_NE(r.exit_code, 0);
    EXPECT_LT(r.exit_code, 128) << "crashed with signal " << r.exit_code - 128;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(input), std::string::npos) << "stderr does not name " << input << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << "stderr does not say '" << what << "': " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / "result.json"));
    for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "left behind " << e.path();
    }
  }
  void writeTask(const Json& j) { writeJsonFileAtomic(dir / "task.json", j); }
  void writeText(const std::string& name, const std::string& text) {
    std::ofstream(dir / name, std::ios::binary) << text;
  }
  TempDir dir;
};

}  // namespace

TEST_F(Cli, TaskRunsGroundingThenDiffusionAndSelection) {
  const RunResult r = grasp({"--task", (dir / "task.json").string(), "--render", (dir / "render.png").string(),
                             "--grasps-ply", (dir / "grippers.ply").string(), "--samples-json",
                             (dir / "samples.json").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json res = readJsonFile(dir / "result.json");
  EXPECT_EQ(res["type"], "unidiffgrasp.result");
  const Json& n = res["candidates"];
  const int rounds = n["rounds"].get<int>();
  EXPECT_GE(rounds, 1);
  EXPECT_LE(rounds, 3);
  expectFunnelOfEverySample(res, readJsonFile(dir / "samples.json"));
  ASSERT_TRUE(std::filesystem::exists(dir / "grippers.ply"));
  if (!res["grasps"].empty()) {
    EXPECT_EQ(readSceneCloud(dir / "grippers.ply").cloud.size(), 56u);  // 7 boxes x 8 corners
  }
  EXPECT_EQ(res["version"], 1);
  EXPECT_EQ(res["id"], "t1");
  ASSERT_TRUE(res["status"] == "ok" || res["status"] == "no_grasp") << res.dump();
  EXPECT_EQ(res["grasps"].size(), res["status"] == "ok" ? 1u : 0u);
  if (res["status"] == "no_grasp") {
    EXPECT_FALSE(res["reason"].get<std::string>().empty());
  }
  EXPECT_LE(n["collision_free"].get<int>(), n["on_part_squeezed"].get<int>());
  EXPECT_TRUE(res["timing_ms"].contains("plan.diffusion"));
  EXPECT_EQ(res["grounding"]["method"], "part-guided");
  EXPECT_GT(res["candidates"]["object_points"].get<int>(), 200);
  EXPECT_GT(res["candidates"]["part_points"].get<int>(), 20);
  EXPECT_TRUE(res["timing_ms"].contains("grounding.masks"));
  EXPECT_EQ(res["grounding"]["camera"], "task");
  const cv::Mat img = cv::imread((dir / "render.png").string());
  EXPECT_EQ(img.cols, halfScene().camera.width);
}

TEST_F(Cli, WhenNoBatchIsWellPlacedTheFirstBatchsGraspStands) {
  // No grasp pads a 1 m^2 patch: the plan draws all three batches, and the
  // grasp it writes is the one of its first batch alone.
  const auto plan = [&](const std::string& extra_rounds, const std::string& name) {
    std::vector<std::string> args{"--task", (dir / "task.json").string(), "--selection.min-patch-area", "1",
                                  "--samples-json", (dir / (name + "_samples.json")).string()};
    if (!extra_rounds.empty()) args.insert(args.end(), {"--selection.extra-rounds", extra_rounds});
    const RunResult r = grasp(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::filesystem::rename(dir / "result.json", dir / (name + ".json"));
    return readJsonFile(dir / (name + ".json"));
  };
  const Json one = plan("0", "one"), three = plan("", "three");
  ASSERT_EQ(one["status"], "ok") << one.dump();
  ASSERT_EQ(three["status"], "ok") << three.dump();
  EXPECT_EQ(one["candidates"]["rounds"], 1);
  EXPECT_EQ(three["candidates"]["rounds"], 3);
  EXPECT_EQ(three["grasps"][0]["T_base_grasp"], one["grasps"][0]["T_base_grasp"]);
  EXPECT_EQ(three["grasps"][0]["joint_positions"], one["grasps"][0]["joint_positions"]);
  expectFunnelOfEverySample(one, readJsonFile(dir / "one_samples.json"));
  expectFunnelOfEverySample(three, readJsonFile(dir / "three_samples.json"));
}

TEST_F(Cli, TwoFlagCommandUsesTheRigCameraAndRecoversTheObject) {
  const BoxScene full = makeBoxScene(false, 1.0);
  writeBoxScene(full, dir.path());
  const RunResult r = grasp({"--scene", (dir / "scene.ply").string(), "--mask", (dir / "part_mask.png").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json res = readJsonFile(dir / "result.json");
  EXPECT_EQ(res["grounding"]["camera"], "rig");
  EXPECT_FALSE(res["grounding"]["object_from_mask"].get<bool>());
  EXPECT_GT(res["candidates"]["object_points"].get<int>(), 500);
}

TEST_F(Cli, DualModeWithTwoMasksReportsTwoRegions) {
  cv::imwrite((dir / "left.png").string(), labelMask(halfScene(), {2}));
  cv::imwrite((dir / "right.png").string(), labelMask(halfScene(), {4}));
  const RunResult r = grasp({"--task", (dir / "task.json").string(), "--mode", "dual", "--mask",
                             (dir / "left.png").string(), "--mask", (dir / "right.png").string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json res = readJsonFile(dir / "result.json");
  EXPECT_EQ(res["mode"], "dual");
  EXPECT_EQ(res["grounding"]["regions"]["split"], "semantic");
  EXPECT_GT(res["grounding"]["regions"]["left_points"].get<int>(), 20);
  // Diffusion per region (--dual.samples-per-arm), then the pair stage's funnel.
  EXPECT_EQ(res["candidates"]["left.samples"].get<int>(), DualArmConfig{}.samples_per_arm);
  EXPECT_EQ(res["candidates"]["right.samples"].get<int>(), DualArmConfig{}.samples_per_arm);
  EXPECT_LE(res["candidates"]["pairs_visited"].get<int>(), res["candidates"]["pairs"].get<int>());
  ASSERT_TRUE(res["status"] == "ok" || res["status"] == "no_grasp") << res.dump();
  if (res["status"] == "ok") {
    ASSERT_EQ(res["grasps"].size(), 2u);
    EXPECT_EQ(res["grasps"][0]["arm"], "left");
    EXPECT_EQ(res["grasps"][1]["arm"], "right");
    EXPECT_GT(res["selection"]["pair_epsilon"].get<double>(), 1e-3);
  } else {
    EXPECT_FALSE(res["reason"].get<std::string>().empty());
  }
  std::printf("dual on the box scene: %s\n", res["status"].get<std::string>().c_str());
}

TEST_F(Cli, DualModeRefusesTheSingleArmBaselines) {
  cv::imwrite((dir / "left.png").string(), labelMask(halfScene(), {2}));
  cv::imwrite((dir / "right.png").string(), labelMask(halfScene(), {4}));
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--mode", "dual", "--mask", (dir / "left.png").string(),
                          "--mask", (dir / "right.png").string(), "--method", "filter"}),
                   "--method", "take part-guided or random-regions");
}

TEST_F(Cli, HelpListsTheFlagsAndTheTunablesWithDefaults) {
  const RunResult r = runProgram(UNIDIFF_GRASP_EXE, {"--help"});
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--scene", "--mask", "--object-mask", "--task", "--out", "--mode", "--samples", "--seed",
                           "--render", "--weights", "--method", "--grounding.object-points", "--diffusion.samples",
                           "--diffusion.annealed-steps", "--collision.allowed-points", "--selection.max-ik-candidates"}) {
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
  }
  EXPECT_NE(r.out.find("2048"), std::string::npos);  // a default shown
}

TEST_F(Cli, MissingSceneFile) {
  expectInputError(grasp({"--scene", (dir / "nope.ply").string(), "--mask", (dir / "part_mask.png").string()}),
                   "nope.ply", "not found");
}

TEST_F(Cli, MissingMaskFile) {
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--mask", (dir / "nope.png").string()}), "nope.png",
                   "not found");
}

TEST_F(Cli, CorruptPly) {
  writeText("scene.ply", "ply\nformat binary_little_endian 1.0\nelement vertex banana\nend_header\n\x01\x02");
  expectInputError(grasp({"--task", (dir / "task.json").string()}), "scene.ply", "corrupt");
}

TEST_F(Cli, DepthImageSceneOfTheWrongKind) {
  cv::imwrite((dir / "depth8.png").string(), cv::Mat1b(halfScene().camera.height, halfScene().camera.width, std::uint8_t(90)));
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--scene", (dir / "depth8.png").string()}), "depth8.png",
                   "16-bit single-channel");
  cv::imwrite((dir / "depth16.png").string(), cv::Mat1w(10, 10, std::uint16_t(900)));
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--scene", (dir / "depth16.png").string()}),
                   "depth16.png", "but the camera is");
}

TEST_F(Cli, NotAPly) {
  writeText("scene.ply", "this is not a point cloud\n");
  expectInputError(grasp({"--task", (dir / "task.json").string()}), "scene.ply", "not a PLY");
}

TEST_F(Cli, TruncatedPly) {
  const auto path = dir / "scene.ply";
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size / 2);
  expectInputError(grasp({"--task", (dir / "task.json").string()}), "scene.ply", "truncated");
}

TEST_F(Cli, ZeroVertexPly) {
  writeText("scene.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n");
  expectInputError(grasp({"--task", (dir / "task.json").string()}), "scene.ply", "zero vertices");
}

TEST_F(Cli, MissingOrTruncatedWeights) {
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--weights", (dir / "nope.bin").string()}), "nope.bin",
                   "cannot open");
  std::ifstream in(std::filesystem::path(UNIDIFF_MODELS_DIR) / "energy" / "energy.bin", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  writeText("cut.bin", bytes.substr(0, bytes.size() / 2));
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--weights", (dir / "cut.bin").string()}), "cut.bin",
                   "truncated");
  EXPECT_FALSE(std::filesystem::exists(dir / "result.json"));
}

TEST_F(Cli, UnknownMethod) {
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--method", "magic"}), "--method", "not one of");
}

TEST_F(Cli, MaskOfAnotherSize) {
  cv::imwrite((dir / "small.png").string(), cv::Mat1b(100, 100, static_cast<unsigned char>(255)));
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--mask", (dir / "small.png").string()}), "small.png",
                   "100x100");
}

TEST_F(Cli, EmptyMask) {
  cv::imwrite((dir / "empty.png").string(), cv::Mat1b(halfScene().labels.size(), static_cast<unsigned char>(0)));
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--mask", (dir / "empty.png").string()}), "empty.png",
                   "empty");
}

TEST_F(Cli, MaskOverInvalidPointsOnly) {
  cv::Mat1b sky(halfScene().labels.size(), static_cast<unsigned char>(0));
  sky(cv::Rect(0, 0, 40, 8)).setTo(255);  // above the table: no return
  cv::imwrite((dir / "sky.png").string(), sky);
  expectInputError(grasp({"--task", (dir / "task.json").string(), "--mask", (dir / "sky.png").string()}), "sky.png",
                   "invalid depth");
}

TEST_F(Cli, TaskThatIsNotJson) {
  writeText("task.json", "{ \"type\": \"unidiffgrasp.task\", ");
  expectInputError(grasp({"--task", (dir / "task.json").string()}), "task.json", "not valid JSON");
}

TEST_F(Cli, TaskOfTheWrongType) {
  Json t = taskJson(halfScene());
  t["type"] = "unidiffgrasp.result";
  writeTask(t);
  expectInputError(grasp({"--task", (dir / "task.json").string()}), "task.json", "type");
}

TEST_F(Cli, TaskOfTheWrongVersion) {
  Json t = taskJson(halfScene());
  t["version"] = 7;
  writeTask(t);
  expectInputError(grasp({"--task", (dir / "task.json").string()}), "task.json", "version");
}

TEST_F(Cli, TaskMissingARequiredField) {
  for (const char* field : {"id", "mode", "scene", "part_masks", "parts"}) {
    Json t = taskJson(halfScene());
    t.erase(field);
    writeTask(t);
    expectInputError(grasp({"--task", (dir / "task.json").string()}), "task.json", field);
  }
}

TEST_F(Cli, CameraPoseThatIsNotRigid) {
  Json t = taskJson(halfScene());
  t["camera"]["T_base_camera"][0][0] = 2.0;  // a scaled rotation
  writeTask(t);
  expectInputError(grasp({"--task", (dir / "task.json").string()}), "T_base_camera", "not a rigid transform");
  t = taskJson(halfScene());
  t["camera"]["T_base_camera"][3][3] = 0.5;
  writeTask(t);
  expectInputError(grasp({"--task", (dir / "task.json").string()}), "T_base_camera", "not a rigid transform");
}

TEST_F(Cli, NoSceneAtAll) {
  expectInputError(grasp({"--mask", (dir / "part_mask.png").string()}), "--scene", "no scene");
}

TEST_F(Cli, OutputFolderThatDoesNotExist) {
  const RunResult r = runProgram(UNIDIFF_GRASP_EXE, {"--task", (dir / "task.json").string(), "--out", (dir / "no/such/r.json").string()});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("output folder"), std::string::npos) << r.err;
}

TEST_F(Cli, UnknownFlagIsOneLine) {
  const RunResult r = grasp({"--scnee", "x.ply"});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--scnee"), std::string::npos) << r.err;
}

TEST_F(Cli, WatchChannelPlansEachTaskAndReportsBadOnesWithoutStopping) {
  const auto channel = dir / "channel";
  std::filesystem::create_directories(channel / "tasks");
  Json t = taskJson(halfScene());
  for (const char* key : {"scene", "object_mask"}) t[key] = (dir / t[key].get<std::string>()).string();
  t["part_masks"] = {(dir / "part_mask.png").string()};
  t["id"] = "first";
  writeJsonFileAtomic(channel / "tasks" / "a.json", t);
  writeText("channel/tasks/b.json", "{ not json");
  t["id"] = "second";
  writeJsonFileAtomic(channel / "tasks" / "c.json", t);
  const RunResult r = runProgram(UNIDIFF_GRASP_EXE, {"--watch", channel.string(), "--watch-idle", "0.5", "--quiet"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(readJsonFile(channel / "results" / "first.json")["status"], "no_model");
  EXPECT_EQ(readJsonFile(channel / "results" / "second.json")["id"], "second");
  EXPECT_TRUE(std::filesystem::exists(channel / "results" / "first.png"));
  EXPECT_TRUE(std::filesystem::exists(channel / "results" / "b.error"));
  EXPECT_NE(r.err.find("b.json"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(channel / "tasks" / "done" / "a.json"));
  EXPECT_FALSE(std::filesystem::exists(channel / "tasks" / "a.json"));
}

TEST(BenchCli, TableBenchmarksHandOverToThePythonBenchmarkAndSayWhenItIsMissing) {
  const RunResult help = runProgram(UNIDIFF_BENCH_EXE, {"table1", "--help"});
  if (help.exit_code == 0) {  // the set-up's .venv is there: its benchmark answers
    EXPECT_NE(help.out.find("--trials"), std::string::npos) << help.out;
  }
  ::setenv("UNIDIFF_PYTHON", "/no/such/python", 1);
  const RunResult r = runProgram(UNIDIFF_BENCH_EXE, {"table2", "--trials", "1"});
  ::unsetenv("UNIDIFF_PYTHON");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("/no/such/python"), std::string::npos) << r.err;
}
