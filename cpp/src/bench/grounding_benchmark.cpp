#include "unidiff/bench/grounding_benchmark.hpp"

#include <iomanip>
#include <map>
#include <thread>

#include "unidiff/bench/statistics.hpp"
#include "unidiff/common/stage_timer.hpp"
#include "unidiff/grounding/grounding.hpp"
#include "unidiff/io/mask.hpp"
#include "unidiff/io/task.hpp"

namespace unidiff {

namespace {

struct Series {
  std::vector<std::string> order;
  std::map<std::string, std::vector<double>> ms;
  void add(const StageTimer& t) {
    for (const auto& [name, v] : t.stages()) {
      if (!ms.count(name)) order.push_back(name);
      ms[name].push_back(v);
    }
    if (!ms.count("total")) order.push_back("total");
    ms["total"].push_back(t.totalMs());
  }
  void print(std::ostream& out) const {
    out << "  " << std::left << std::setw(30) << "stage" << std::right << std::setw(10) << "median" << std::setw(10)
        << "p95" << "   (ms)\n";
    for (const auto& name : order) {
      const auto& v = ms.at(name);
      out << "  " << std::left << std::setw(30) << name << std::right << std::fixed << std::setprecision(1)
          << std::setw(10) << quantile(v, 0.5) << std::setw(10) << quantile(v, 0.95) << "\n";
    }
  }
};

}  // namespace

int runGroundingBenchmark(const std::filesystem::path& task_file, int runs, std::ostream& out) {
  const Task task = loadTask(task_file);
  const Camera camera = task.camera ? *task.camera : loadRigCamera();
  Series with_mask, without_mask;
  std::size_t points = 0, width = 0, height = 0, p_size = 0, pt_size = 0, p_recovered = 0;
  for (int run = 0; run < runs; ++run) {
    for (bool use_object_mask : {true, false}) {
      if (use_object_mask == false && !task.object_mask) continue;
      StageTimer t;
      const SceneScan scan = readScene({task.scene, task.rgb, task.depth_unit_m}, camera);
      t.mark("read_scene");
      GroundingInputs in;
      in.scene_camera = &scan.cloud;
      in.scene_name = task.scene.string();
      in.camera = camera;
      in.mode = task.mode;
      for (const auto& m : task.part_masks) in.part_masks.push_back({readMask(m), m.string()});
      if (use_object_mask && task.object_mask) in.object_mask = NamedMask{readMask(*task.object_mask), task.object_mask->string()};
      t.mark("read_masks");
      const GroundedScene g = ground(in, GroundingConfig{});
      t.add(g.timing, "grounding.");
      (use_object_mask ? with_mask : without_mask).add(t);
      points = scan.cloud.size();
      width = scan.cloud.width;
      height = scan.cloud.height;
      if (use_object_mask) {
        p_size = g.object.size();
        pt_size = static_cast<std::size_t>(g.counts.at("part_points"));
      } else {
        p_recovered = g.object.size();
      }
    }
  }
  out << "grounding benchmark: " << task_file.string() << "\n"
      << "  cloud " << width << "x" << height << " (" << points << " vertices), " << runs << " runs, "
      << std::thread::hardware_concurrency() << " hardware threads\n"
      << "  P " << p_size << " points, Pt " << pt_size << " points (object mask); P " << p_recovered
      << " points (recovered without it)\n\n"
      << "with the object mask:\n";
  with_mask.print(out);
  if (!without_mask.order.empty()) {
    out << "\nwithout it (table plane RANSAC + Euclidean clustering):\n";
    without_mask.print(out);
  }
  return 0;
}

}  // namespace unidiff
