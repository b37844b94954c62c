#include "unidiff/dataset/object_labeller.hpp"

#include <chrono>

#include "unidiff/collision/mesh_collider.hpp"
#include "unidiff/dataset/labelled_mesh.hpp"
#include "unidiff/dataset/npy.hpp"
#include "unidiff/common/error.hpp"
#include "unidiff/io/json_file.hpp"

namespace unidiff {

namespace {

std::vector<SampledGrasp> readGivenGrasps(const std::filesystem::path& file) {
  std::vector<std::size_t> shape;
  const std::vector<double> v = readNpyFloats(file, shape);
  if (shape.size() != 3 || shape[1] != 4 || shape[2] != 4) throw InputError(file.string(), "expected an (N, 4, 4) array of poses");
  std::vector<SampledGrasp> out;
  for (std::size_t i = 0; i < shape[0]; ++i) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) m(r, c) = v[16 * i + static_cast<std::size_t>(4 * r + c)];
    }
    out.push_back({toIsometry(m, file.string() + " pose " + std::to_string(i), 1e-4), GraspKind::Given});
  }
  return out;
}

}  // namespace

LabelStats labelObject(const GripperCollisionModel& collision_model, const ObjectLabelJob& job, const LabellerConfig& cfg) {
  const auto start = std::chrono::steady_clock::now();
  const GripperModel& gripper = collision_model.gripper();
  const LabelledMesh mesh = LabelledMesh::load(job.mesh, job.parts);
  const SurfacePoints surface = sampleSurface(mesh, cfg.surface_spacing, 2000, 200000, job.seed);
  const MeshCollider collider(collision_model, mesh.vertices, mesh.triangles);
  const Eigen::Vector3d lo = mesh.vertices.colwise().minCoeff().transpose();
  const Eigen::Vector3d hi = mesh.vertices.colwise().maxCoeff().transpose();
  const double characteristic_length = std::max(0.5 * (hi - lo).norm(), 1e-3);
  const double open = gripper.widthMax();
  const auto collides = [&](const Isometry3& T, double w) { return collider.collides(T, w); };

  std::mt19937_64 rng(job.seed);
  std::vector<SampledGrasp> grasps;
  if (!job.grasps_in.empty()) {
    grasps = readGivenGrasps(job.grasps_in);
  } else {
    grasps = sampleAntipodal(gripper, surface, cfg.antipodal, cfg.sampler, rng);
    const std::vector<SampledGrasp> near = sampleNearSurface(gripper, surface, cfg.near_surface, cfg.sampler, rng);
    grasps.insert(grasps.end(), near.begin(), near.end());
  }

  std::vector<GraspLabel> labels;
  std::vector<Isometry3> positives;
  for (const SampledGrasp& g : grasps) {
    labels.push_back(labelGrasp(gripper, collides, surface, g.T_object_grasp, open, characteristic_length, cfg.label));
    if (labels.back().positive()) positives.push_back(g.T_object_grasp);
  }
  const int hard_negatives = job.grasps_in.empty() ? cfg.hard_negatives : 0;
  for (const SampledGrasp& g : perturb(positives, hard_negatives, cfg.sampler, rng)) {
    grasps.push_back(g);
    labels.push_back(labelGrasp(gripper, collides, surface, g.T_object_grasp, open, characteristic_length, cfg.label));
  }

  LabelStats stats;
  std::vector<float> poses, rows;
  for (std::size_t i = 0; i < grasps.size(); ++i) {
    const Eigen::Matrix4d m = grasps[i].T_object_grasp.matrix();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) poses.push_back(static_cast<float>(m(r, c)));
    }
    const std::vector<float> row = labelRow(labels[i], static_cast<int>(grasps[i].kind));
    rows.insert(rows.end(), row.begin(), row.end());
    if (labels[i].positive()) {
      ++stats.positives;
      if (labels[i].part_plus == labels[i].part_minus) ++stats.positives_on_part[labels[i].part_plus];
    }
  }
  stats.grasps = static_cast<int>(grasps.size());
  std::filesystem::create_directories(job.out_dir);
  writeNpyFloat32(job.out_dir / "grasps.npy", poses, {grasps.size(), 4, 4});
  writeNpyFloat32(job.out_dir / "labels.npy", rows, {grasps.size(), labelColumns().size()});
  Json parts = Json::object();
  for (const auto& [part, count] : stats.positives_on_part) parts[std::to_string(part)] = count;
  writeJsonFileAtomic(job.out_dir / "labels.json",
                      Json{{"type", "unidiffgrasp.grasp_labels"},
                           {"version", 1},
                           {"gripper", gripper.name()},
                           {"frame", "object mesh frame; T_object_grasp per row of grasps.npy"},
                           {"open_width", open},
                           {"friction", cfg.label.force_closure.friction},
                           {"min_epsilon", cfg.label.force_closure.min_epsilon},
                           {"columns", labelColumns()},
                           {"kinds", {"antipodal", "near_surface", "hard_negative", "given"}},
                           {"mesh", job.mesh.string()},
                           {"seed", job.seed},
                           {"grasps", stats.grasps},
                           {"positives", stats.positives},
                           {"positives_on_part", parts}});
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace unidiff
