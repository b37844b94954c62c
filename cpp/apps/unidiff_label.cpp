// unidiff_label: labelled grasps for ground-truth object meshes (training data).
#include <atomic>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "unidiff/app/cli_program.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/dataset/object_labeller.hpp"

using namespace unidiff;

namespace {

std::vector<ObjectLabelJob> readJobList(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file, "file not found");
  std::vector<ObjectLabelJob> jobs;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream s(line);
    ObjectLabelJob j;
    std::string mesh, parts, out;
    if (!(s >> mesh >> parts >> out >> j.seed)) throw InputError(file, "line " + std::to_string(n) + ": expected 'mesh.ply parts.npy out_dir seed'");
    j.mesh = mesh;
    j.parts = parts;
    j.out_dir = out;
    jobs.push_back(j);
  }
  return jobs;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Labels grasps on ground-truth object meshes with the runtime's collision (FCL), contact and\n"
               "force-closure (Ferrari-Canny, qhull) checks; writes grasps.npy, labels.npy, labels.json per object.",
               "unidiff_label"};
  ObjectLabelJob single;
  std::string mesh, parts, out, list;
  LabellerConfig cfg;
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  app.add_option("--mesh", mesh, "object mesh PLY (m)");
  app.add_option("--parts", parts, ".npy with a part index per face");
  app.add_option("--out", out, "output folder");
  app.add_option("--seed", single.seed, "seed")->capture_default_str();
  std::string grasps_in;
  app.add_option("--grasps-in", grasps_in, "label these poses (.npy, N x 4 x 4, T_object_grasp) instead of sampling");
  app.add_option("--list", list, "file of jobs, one per line: mesh.ply parts.npy out_dir seed");
  app.add_option("--threads", threads, "worker threads")->capture_default_str();
  app.add_option("--antipodal", cfg.antipodal, "antipodal candidates per object")->capture_default_str();
  app.add_option("--near-surface", cfg.near_surface, "random near-surface candidates per object")->capture_default_str();
  app.add_option("--hard-negatives", cfg.hard_negatives, "perturbed positives per object")->capture_default_str();
  app.add_option("--friction", cfg.label.force_closure.friction, "friction coefficient at the pads")->capture_default_str();
  app.add_option("--min-epsilon", cfg.label.force_closure.min_epsilon, "Ferrari-Canny threshold of force closure")
      ->capture_default_str();
  bool quiet = false;
  app.add_flag("--quiet", quiet, "no progress lines");

  return runCliProgram("unidiff_label", app, argc, argv, [&] {
    std::vector<ObjectLabelJob> jobs;
    if (!list.empty()) {
      jobs = readJobList(list);
    } else {
      if (mesh.empty() || parts.empty() || out.empty()) throw InputError("--mesh/--parts/--out", "give all three, or --list");
      single.mesh = mesh;
      single.parts = parts;
      single.out_dir = out;
      single.grasps_in = grasps_in;
      jobs.push_back(single);
    }
    const GripperCollisionModel gripper(GripperModel::loadDefault());
    std::atomic<std::size_t> next{0}, done{0};
    std::atomic<long long> total_grasps{0}, total_positives{0};
    std::mutex io;
    std::string first_error;
    const auto start = std::chrono::steady_clock::now();
    auto worker = [&] {
      for (std::size_t i = next++; i < jobs.size(); i = next++) {
        try {
          const LabelStats s = labelObject(gripper, jobs[i], cfg);
          total_grasps += s.grasps;
          total_positives += s.positives;
          const std::size_t k = ++done;
          if (!quiet) {
            const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            std::lock_guard<std::mutex> lock(io);
            std::fprintf(stderr, "[%zu/%zu] %s: %d grasps, %d positive, %.2f s (%.0f grasps/s, eta %.0f s)\n", k, jobs.size(),
                         jobs[i].mesh.filename().c_str(), s.grasps, s.positives, s.seconds,
                         static_cast<double>(total_grasps) / el, el / static_cast<double>(k) * static_cast<double>(jobs.size() - k));
          }
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(io);
          if (first_error.empty()) first_error = e.what();
          next = jobs.size();  // stop handing out work
        }
      }
    };
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < std::min<std::size_t>(threads, jobs.size()); ++t) pool.emplace_back(worker);
    for (auto& t : pool) t.join();
    if (!first_error.empty()) throw InputError("job", first_error);
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("labelled %zu objects, %lld grasps (%lld positive) in %.1f s: %.2f objects/s, %.0f grasps/s\n", jobs.size(),
                static_cast<long long>(total_grasps), static_cast<long long>(total_positives), el,
                static_cast<double>(jobs.size()) / el, static_cast<double>(total_grasps) / el);
    return 0;
  });
}
