#include "unidiff/app/grasp_cli.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <opencv2/imgproc.hpp>

#include "unidiff/app/cli_program.hpp"
#include "unidiff/app/planner.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/common/paths.hpp"
#include "unidiff/config.hpp"
#include "unidiff/grounding/grounding.hpp"
#include "unidiff/io/atomic_write.hpp"
#include "unidiff/io/gripper_mesh.hpp"
#include "unidiff/io/json_file.hpp"
#include "unidiff/io/mask.hpp"
#include "unidiff/io/overlay.hpp"
#include "unidiff/io/png.hpp"
#include "unidiff/io/result.hpp"
#include "unidiff/io/task.hpp"

namespace unidiff {

namespace {

struct GraspOptions {
  std::string scene;
  std::string rgb;
  double depth_unit_m = 0;  // 0: the task's, else 1 mm
  std::vector<std::string> masks;
  std::string object_mask;
  std::string task;
  std::string out = "result.json";
  std::string mode;
  int samples = 0;  // 0: --diffusion.samples
  std::string method = "part-guided";
  std::uint64_t seed = 0;
  std::string render;
  std::string grasps_ply;
  std::string samples_json;
  std::string weights;
  bool quiet = false;
  std::string watch;
  double watch_idle_s = 0;
};

/// Everything one plan needs, after the task file and the flags are merged.
struct PlanInputs {
  std::string id = "cli";
  SceneSource scene;
  std::vector<std::filesystem::path> part_masks;
  std::optional<std::filesystem::path> object_mask;
  ArmMode mode = ArmMode::Single;
  Camera camera;
  bool camera_from_rig = true;
};

PlanInputs mergeInputs(const GraspOptions& o) {
  PlanInputs p;
  if (!o.task.empty()) {
    const Task t = loadTask(o.task);
    p.id = t.id;
    p.scene = {t.scene, t.rgb, t.depth_unit_m};
    p.part_masks = t.part_masks;
    p.object_mask = t.object_mask;
    p.mode = t.mode;
    if (t.camera) {
      p.camera = *t.camera;
      p.camera_from_rig = false;
    }
  }
  // Flags override the task.
  if (!o.scene.empty()) p.scene = {o.scene, std::nullopt, p.scene.depth_unit_m};
  if (!o.rgb.empty()) p.scene.colour = std::filesystem::path(o.rgb);
  if (o.depth_unit_m < 0) throw InputError("--depth-unit", "must be positive metres per count");
  if (o.depth_unit_m > 0) p.scene.depth_unit_m = o.depth_unit_m;
  if (!o.masks.empty()) p.part_masks.assign(o.masks.begin(), o.masks.end());
  if (!o.object_mask.empty()) p.object_mask = std::filesystem::path(o.object_mask);
  if (!o.mode.empty()) p.mode = parseArmMode(o.mode, "--mode");
  if (p.scene.file.empty()) throw InputError("--scene", "no scene cloud given (use --scene or --task)");
  if (p.part_masks.empty()) throw InputError("--mask", "no part mask given (use --mask or --task)");
  if (p.part_masks.size() > 2) throw InputError("--mask", "at most two part masks (the two regions of a dual-arm task)");
  if (p.mode == ArmMode::Single && p.part_masks.size() == 2) {
    throw InputError("--mask", "two part masks need --mode dual");
  }
  if (p.camera_from_rig) p.camera = loadRigCamera();
  return p;
}

Json countsToJson(const std::map<std::string, long long>& counts) {
  Json j = Json::object();
  for (const auto& [k, v] : counts) j[k] = v;
  return j;
}

Json samplesToJson(const std::vector<SampledGrasp>& samples) {
  Json list = Json::array();
  for (const SampledGrasp& s : samples) {
    Json j = {{"T_base_grasp", matrix4ToJson(s.T_base_grasp.matrix())},
              {"energy", s.energy},
              {"on_part", s.on_part},
              {"region", s.region},
              {"fate", toString(s.fate.fate)}};
    if (!s.fate.why.empty()) j["why"] = s.fate.why;
    list.push_back(std::move(j));
  }
  return {{"type", "unidiffgrasp.samples"}, {"version", 2}, {"samples", list}};
}

void renderPlan(const std::filesystem::path& file, const SceneScan& scan, const Camera& camera, const GroundedScene& g,
                const Result& r, const std::vector<SampledGrasp>& samples, const GripperModel& gripper) {
  cv::Mat3b img = sceneImage(scan, camera);
  drawPoints(img, g.object, camera, cv::Scalar(60, 200, 60), 1);
  const cv::Scalar part_colours[] = {cv::Scalar(40, 40, 230), cv::Scalar(230, 120, 30)};
  if (g.regions) {
    drawPoints(img, g.regions->left, camera, part_colours[0], 2);
    drawPoints(img, g.regions->right, camera, part_colours[1], 2);
  } else {
    for (std::size_t i = 0; i < g.parts.size(); ++i) drawPoints(img, g.parts[i], camera, part_colours[i % 2], 2);
  }
  // Every sample's centre as a small dot (yellow on the part, grey elsewhere), the chosen gripper on top.
  Cloud on_part, elsewhere;
  for (const SampledGrasp& s : samples) {
    const Eigen::Vector3f p = (s.T_base_grasp * gripper.graspCentre()).cast<float>();
    (s.on_part ? on_part : elsewhere).push_back(pcl::PointXYZ(p.x(), p.y(), p.z()));
  }
  drawPoints(img, elsewhere, camera, cv::Scalar(160, 160, 160), 3);
  drawPoints(img, on_part, camera, cv::Scalar(0, 220, 255), 3);
  for (const GraspResult& gr : r.grasps) drawGripper(img, gripper, gr.T_base_grasp, gr.open_width, camera, cv::Scalar(255, 0, 255), 2);
  addInset(img, g.object, camera);
  const std::string legend = g.regions ? "green: object P   red: left region   blue: right region"
                                       : "green: object P   red: target part Pt   dots: sample centres (yellow on Pt)";
  cv::putText(img, legend, cv::Point(20, 40), cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  std::string status = std::string("status ") + toString(r.status);
  if (r.grasps.size() == 1) {
    char buf[160];
    std::snprintf(buf, sizeof buf, ": %s arm, width %.1f mm, energy %.2f (magenta)", r.grasps[0].arm.c_str(),
                  1e3 * r.grasps[0].width, r.grasps[0].energy);
    status += buf;
  } else if (r.grasps.size() == 2) {
    char buf[200];
    std::snprintf(buf, sizeof buf, ": pair %.0f mm apart, epsilon %.3f, energies %.2f / %.2f (magenta)",
                  1e3 * r.selection.value("pair_distance_m", 0.0), r.selection.value("pair_epsilon", 0.0),
                  r.grasps[0].energy, r.grasps[1].energy);
    status += buf;
  } else {
    status += ": " + r.reason;
  }
  cv::putText(img, status, cv::Point(20, 80), cv::FONT_HERSHEY_SIMPLEX, 0.8, cv::Scalar(255, 255, 255), 2, cv::LINE_AA);
  writePngAtomic(file, img);
}

int plan(const GraspOptions& o, const PlannerConfig& base_cfg, const GraspPlanner& planner) {
  StageTimer timer;
  const PlanInputs in = mergeInputs(o);
  if (o.samples < 0) throw InputError("--samples", "must be positive");
  PlannerConfig cfg = base_cfg;
  if (o.samples > 0) cfg.diffusion.samples = o.samples;
  if (cfg.diffusion.samples <= 0) throw InputError("--diffusion.samples", "must be positive");
  cfg.method = parseGraspMethod(o.method);
  const bool dual_method = cfg.method == GraspMethod::PartGuided || cfg.method == GraspMethod::RandomRegions;
  const bool single_method = cfg.method != GraspMethod::RandomRegions;
  if (in.mode == ArmMode::Dual && !dual_method) {
    throw InputError("--method", "dual-arm tasks take part-guided or random-regions, not '" + o.method + "'");
  }
  if (in.mode == ArmMode::Single && !single_method) {
    throw InputError("--method", "random-regions is a dual-arm baseline; single-arm tasks take object, filter, part-guided");
  }
  cfg.collision.validate();
  cfg.shadow.validate();
  cfg.selection.placement.validate();
  const std::filesystem::path out(o.out);
  requireOutputFolder(out);  // refuse bad output paths before any work
  if (!o.render.empty()) requireOutputFolder(o.render);
  if (!o.grasps_ply.empty()) requireOutputFolder(o.grasps_ply);
  if (!o.samples_json.empty()) requireOutputFolder(o.samples_json);

  const SceneScan scan = readScene(in.scene, in.camera);
  GroundingInputs gi;
  gi.scene_camera = &scan.cloud;
  gi.scene_name = in.scene.file.string();
  gi.camera = in.camera;
  gi.mode = in.mode;
  for (const auto& m : in.part_masks) gi.part_masks.push_back({readMask(m), m.string()});
  if (in.object_mask) gi.object_mask = NamedMask{readMask(*in.object_mask), in.object_mask->string()};
  timer.mark("read_inputs");

  const GroundedScene g = ground(gi, cfg.grounding);
  timer.add(g.timing, "grounding.");

  Result r;
  r.id = in.id;
  r.mode = in.mode;
  r.grounding = {{"counts", countsToJson(g.counts)},
                 {"object_from_mask", g.object_from_mask},
                 {"camera", in.camera_from_rig ? "rig" : "task"}};
  if (g.regions) {
    r.grounding["regions"] = {{"split", toString(g.regions->split)},
                              {"left_points", g.regions->left.size()},
                              {"right_points", g.regions->right.size()}};
  }
  r.grounding["method"] = toString(cfg.method);
  r.candidates = {{"object_points", static_cast<long long>(g.object.size())}, {"part_points", g.counts.at("part_points")}};
  std::vector<SampledGrasp> samples;
  StageTimer plan_timer;
  planner.plan(g, in.camera, cfg, o.seed, r, plan_timer, &samples);
  timer.add(plan_timer, "plan.");
  if (!o.render.empty()) {
    renderPlan(o.render, scan, in.camera, g, r, samples, planner.gripper());
    timer.mark("render");
  }
  if (!o.grasps_ply.empty()) {
    std::vector<GripperDrawing> drawn;
    for (const GraspResult& gr : r.grasps) drawn.push_back({gr.T_camera_grasp, gr.open_width, cv::Vec3b(255, 0, 255)});
    writeGripperPly(o.grasps_ply, planner.gripper(), drawn);
  }
  if (!o.samples_json.empty()) writeJsonFileAtomic(o.samples_json, samplesToJson(samples));
  for (const auto& s : timer.stages()) r.timing_ms.push_back(s);
  r.timing_ms.emplace_back("total", timer.totalMs());
  writeResult(out, r);

  if (!o.quiet) {
    std::printf("grounding: P %zu points (%s), Pt %lld points in %zu region(s), scene %zu points\n", g.object.size(),
                g.object_from_mask ? "object mask" : "recovered by table removal + clustering",
                g.counts.at("part_points"), g.parts.size(), g.scene.size());
    std::printf("candidates:");
    for (const auto& [stage, n] : r.candidates) std::printf(" %s %lld", stage.c_str(), n);
    std::printf("\n");
    for (const GraspResult& gr : r.grasps) {
      const Eigen::Vector3d p = gr.T_base_grasp.translation();
      std::printf("grasp: %s arm at (%.3f, %.3f, %.3f) m in base, width %.1f mm, energy %.3f\n", gr.arm.c_str(), p.x(), p.y(),
                  p.z(), 1e3 * gr.width, gr.energy);
    }
    if (r.grasps.size() == 2) {
      std::printf("pair: %.0f mm between the gripper centres, force-closure epsilon %.4f\n",
                  1e3 * r.selection.value("pair_distance_m", 0.0), r.selection.value("pair_epsilon", 0.0));
    }
    for (const auto& [stage, ms] : r.timing_ms) std::printf("  %-28s %8.1f ms\n", stage.c_str(), ms);
    std::printf("status: %s%s%s\nwrote %s%s%s\n", toString(r.status), r.reason.empty() ? "" : ": ", r.reason.c_str(), out.string().c_str(),
                o.render.empty() ? "" : " and ", o.render.c_str());
  }
  return 0;
}

/// Serves a channel folder: each DIR/tasks/*.json (written atomically by the
/// Python layer) is planned into DIR/results/<id>.json (+ <id>.png), then moved
/// to DIR/tasks/done/. A bad task gets DIR/results/<file>.error (one line) and
/// the loop goes on. Stops when DIR/stop exists or after `idle_s` seconds
/// without a task (0 = never).
int serveChannel(const GraspOptions& base, const PlannerConfig& cfg, const GraspPlanner& planner) {
  namespace fs = std::filesystem;
  const fs::path dir(base.watch);
  const fs::path tasks = dir / "tasks", results = dir / "results", done = tasks / "done";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError(base.watch, "channel folder does not exist");
  fs::create_directories(tasks);
  fs::create_directories(results);
  fs::create_directories(done);
  auto idle_since = std::chrono::steady_clock::now();
  if (!base.quiet) std::printf("serving %s (tasks/*.json -> results/<id>.json)\n", dir.string().c_str());
  std::fflush(stdout);
  while (!fs::exists(dir / "stop", ec)) {
    std::vector<fs::path> pending;
    for (const auto& e : fs::directory_iterator(tasks, ec)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && e.path().extension() == ".json" && name[0] != '.') pending.push_back(e.path());
    }
    std::sort(pending.begin(), pending.end());
    for (const fs::path& task : pending) {
      GraspOptions o = base;
      o.task = task.string();
      try {
        const std::string id = loadTask(task).id;
        o.out = (results / (id + ".json")).string();
        o.render = (results / (id + ".png")).string();
        plan(o, cfg, planner);
      } catch (const std::exception& e) {
        std::ofstream(results / (task.stem().string() + ".error")) << e.what() << '\n';
        std::fprintf(stderr, "unidiff_grasp: error: %s\n", e.what());
      }
      fs::rename(task, done / task.filename(), ec);
      if (ec) fs::remove(task, ec);
      idle_since = std::chrono::steady_clock::now();
    }
    if (base.watch_idle_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - idle_since).count() > base.watch_idle_s) {
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return 0;
}

}  // namespace

int runGraspCli(int argc, char** argv) {
  CLI::App app{
      "UniDiffGrasp: a task-oriented grasp on the named part of an object, from one RGB-D view.\n"
      "Reads the scene cloud and the part mask(s) (or a task.json), grounds them into the object cloud P\n"
      "and part cloud(s) Pt in the robot base frame, and writes result.json.",
      "unidiff_grasp"};
  GraspOptions o;
  PlannerConfig cfg;
  app.add_option("--scene", o.scene,
                 "scene.ply: points in the camera frame (m), organized or unorganized; or depth.png: 16-bit depth "
                 "image (0 = no return) of the task's (or the rig's) camera");
  app.add_option("--rgb", o.rgb, "with a depth.png scene: its colour image, drawn under --render");
  app.add_option("--depth-unit", o.depth_unit_m, "with a depth.png scene: metres per count (default: the task's, else 0.001)");
  app.add_option("--mask", o.masks, "part mask PNG (non-zero = inside); twice for the two regions of a dual-arm task")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--object-mask", o.object_mask, "object mask PNG; without it the object is recovered around the part");
  app.add_option("--task", o.task, "task.json written by the Python layer; flags override its fields");
  app.add_option("--out", o.out, "result.json to write (whole or not at all)")->capture_default_str();
  app.add_option("--mode", o.mode, "single | dual (default: the task's, else single)")
      ->check(CLI::IsMember({"single", "dual"}));
  app.add_option("--samples", o.samples, "diffusion samples (default: --diffusion.samples)");
  app.add_option("--method", o.method, "part-guided (ours) | object (unconstrained on P) | filter (unconstrained, kept on Pt)")
      ->capture_default_str();
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  app.add_option("--render", o.render, "PNG of the scene with what was grounded and chosen drawn in");
  app.add_option("--grasps-ply", o.grasps_ply, "PLY of the chosen gripper(s) as boxes, camera frame (opens with scene.ply)");
  app.add_option("--samples-json", o.samples_json,
                 "JSON of every diffusion sample (base frame, E(H,0,P), on the part), before any selection");
  app.add_option("--weights", o.weights, "exported energy weights (default: models/energy/energy.bin)");
  app.add_flag("--quiet", o.quiet, "print nothing on success");
  app.add_option("--watch", o.watch, "serve a channel folder: DIR/tasks/*.json -> DIR/results/<id>.json (+ .png)");
  app.add_option("--watch-idle", o.watch_idle_s, "with --watch: stop after this many seconds without a task (0 = never; "
                                                  "creating DIR/stop also stops it)")->capture_default_str();
  addConfigOptions(app, cfg);

  return runCliProgram("unidiff_grasp", app, argc, argv, [&] {
    parseGraspMethod(o.method);  // a bad --method fails before the models load
    const GraspPlanner planner(o.weights);
    return o.watch.empty() ? plan(o, cfg, planner) : serveChannel(o, cfg, planner);
  });
}

}  // namespace unidiff
