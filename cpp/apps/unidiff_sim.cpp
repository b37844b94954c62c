// unidiff_sim: executes a result.json on the simulated Baxter (Bullet) in a
// scene whose ground truth is known, and reports whether the grasp held.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <CLI/CLI.hpp>

#include "unidiff/app/cli_program.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/common/paths.hpp"
#include "unidiff/io/atomic_write.hpp"
#include "unidiff/io/overlay.hpp"
#include "unidiff/io/png.hpp"
#include "unidiff/sim/frame_renderer.hpp"
#include "unidiff/sim/grasp_execution.hpp"

using namespace unidiff;

int main(int argc, char** argv) {
  CLI::App app{"Executes a planned grasp (result.json) on the simulated Baxter in Bullet: neutral -> pre-grasp ->\n"
               "grasp -> close -> lift 0.15 m -> hold 2 s; success when the target is >= 0.10 m up and touches\n"
               "both fingers of every gripper used.",
               "unidiff_sim"};
  std::string scene_dir, result_file, out_file, frames_dir;
  bool quiet = false;
  SimConfig cfg;
  app.add_option("--scene", scene_dir, "scene folder with gt/gt.json and the object meshes")->required();
  app.add_option("--result", result_file, "result.json of unidiff_grasp (status ok)")->required();
  app.add_option("--out", out_file, "write the outcome here (unidiffgrasp.sim_outcome v1)");
  app.add_option("--frames", frames_dir, "write PNG frames (every 0.1 s simulated) into this folder");
  app.add_flag("--quiet", quiet, "print nothing on success");
  app.add_option("--time-step", cfg.time_step, "s; the fixed physics step (the convergence study's knob)")
      ->capture_default_str()
      ->check(CLI::Range(1e-5, 0.1));
  app.add_option("--lift-step", cfg.lift_step, "m between the lift's IK waypoints (0: one joint-space move)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.15));
  app.add_option("--solver-iterations", cfg.solver_iterations, "constraint solver iterations per step")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  app.add_option("--close-follow", cfg.close_follow_max,
                 "m the hand may move along its closing axis to follow its fingers as they close (0: it holds still)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.05));

  return runCliProgram("unidiff_sim", app, argc, argv, [&] {
    const auto start = std::chrono::steady_clock::now();
    if (!out_file.empty()) requireOutputFolder(out_file);
    std::error_code ec;
    if (!frames_dir.empty() && !std::filesystem::is_directory(frames_dir, ec)) {
      throw InputError(frames_dir, "frames folder not found");
    }
    const RobotModel robot = RobotModel::loadDefault();
    const GripperModel gripper = GripperModel::loadDefault();
    const GraspPlan plan = readGraspPlan(result_file, robot);
    const SceneTruth scene = loadSceneTruth(scene_dir);

    GraspSimulation sim(scene, robot, gripper, cfg);
    int frame = 0;
    std::function<void(const GraspSimulation&)> on_frame;
    if (!frames_dir.empty()) {
      on_frame = [&](const GraspSimulation& s) {
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", frame++);
        writePngAtomic(std::filesystem::path(frames_dir) / name, renderFrame(s));
      };
    }
    const SimOutcome o = sim.execute(plan, on_frame);
    if (!out_file.empty()) writeJsonFileAtomic(out_file, toJson(o));
    if (!quiet) {
      // lost_in names the first phase in which a finger lost touch, for a moment or for good.
      const std::string held = o.lost_in.empty() ? "both fingers touching throughout"
                               : o.success       ? "a finger lost touch for a moment in the " + o.lost_in
                                                 : "lost in the " + o.lost_in;
      std::printf("%s: target lifted %.3f m, %s\n", o.success ? "success" : "failure", o.lift_height, held.c_str());
      for (const FingerContacts& c : o.contacts) {
        std::printf("  %s gripper: %d / %d contact points on the +y / -y finger, pads %.1f mm apart\n", armName(c.arm),
                    c.pos_y, c.neg_y, 1e3 * c.width);
      }
      std::printf("  at the grasp: %.1f mm from the planned pose, joints within %.3f rad\n",
                  1e3 * o.approach_position_error, o.approach_joint_error);
      if (!o.approach_contacts.empty()) {
        std::string touching;
        for (const std::string& c : o.approach_contacts) touching += (touching.empty() ? "" : ", ") + c;
        std::printf("  touching after the approach: %s\n", touching.c_str());
      }
      std::printf("  close: the hands followed their fingers by up to %.1f mm\n", 1e3 * o.close_hand_shift);
      std::printf("  lift: the grippers kept within %.1f mm of their vertical lines\n", 1e3 * o.lift_deviation);
      std::printf("  the target moved %.3f m before the fingers closed; other objects moved by up to %.3f m\n",
                  o.target_moved_in_approach, o.others_moved);
      std::printf("  target %.3f kg, %zu convex hulls; %.2f s simulated in %ld steps, %.2f s wall (%.2f s with set-up)\n",
                  o.target_mass, o.target_hulls, o.sim_seconds, o.steps, o.wall_seconds,
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
      if (!out_file.empty()) std::printf("wrote %s\n", out_file.c_str());
    }
    return 0;
  });
}
