#include "unidiff/grounding/grounding.hpp"

#include <opencv2/imgproc.hpp>

#include "unidiff/common/error.hpp"
#include "unidiff/grounding/cloud_filter.hpp"
#include "unidiff/grounding/image_index.hpp"
#include "unidiff/grounding/mask_cleanup.hpp"
#include "unidiff/grounding/object_recovery.hpp"

namespace unidiff {

namespace {

void checkMaskHasData(const NamedMask& m, const ImageIndex& index) {
  if (cv::countNonZero(m.mask) == 0) throw InputError(m.name, "mask is empty (no non-zero pixel)");
  cv::Mat1b valid;
  cv::compare(index.depth, index.depth, valid, cv::CMP_EQ);
  if (cv::countNonZero(m.mask & valid) == 0) throw InputError(m.name, "mask covers only invalid depth (NaN or zero) points");
}

cv::Mat1b cleanOrThrow(const NamedMask& m, const cv::Mat1b& unreliable, const GroundingConfig& cfg) {
  cv::Mat1b c = cleanMask(m.mask, unreliable, cfg);
  if (cv::countNonZero(c) == 0) {
    throw InputError(m.name, "mask has no reliable pixel left after dropping depth edges and specks smaller than " +
                                 std::to_string(cfg.min_component_pixels) + " pixels");
  }
  return c;
}

/// `raw` without its statistical outliers (kept in `dense` when given), down-sampled to about `target` points.
Cloud cleanPoints(const Cloud& raw, int target, const GroundingConfig& cfg, const std::string& name,
                  Cloud* dense = nullptr) {
  Cloud inliers = removeStatisticalOutliers(raw, cfg.outlier_neighbours, cfg.outlier_std_ratio);
  Cloud c = voxelDownsampleToCount(inliers, target);
  if (dense) *dense = std::move(inliers);
  if (static_cast<int>(c.size()) < cfg.min_points) {
    throw InputError(name, "only " + std::to_string(c.size()) + " valid points after clean-up (need " +
                               std::to_string(cfg.min_points) + ")");
  }
  return c;
}

}  // namespace

GroundedScene ground(const GroundingInputs& in, const GroundingConfig& cfg) {
  if (in.scene_camera == nullptr || in.part_masks.empty() || in.part_masks.size() > 2) {
    throw std::invalid_argument("ground(): a scene cloud and one or two part masks are required");
  }
  GroundedScene out;
  StageTimer& timer = out.timing;
  const Cloud& cloud = *in.scene_camera;
  const Isometry3& T_base_camera = in.camera.T_base_camera;

  // --- pixels <-> points -----------------------------------------------------
  const cv::Size size = in.part_masks.front().mask.size();
  std::vector<const NamedMask*> all;
  for (const auto& m : in.part_masks) all.push_back(&m);
  if (in.object_mask) all.push_back(&*in.object_mask);
  for (const NamedMask* m : all) {
    if (m->mask.size() != size) {
      throw InputError(m->name, "mask is " + std::to_string(m->mask.cols) + "x" + std::to_string(m->mask.rows) +
                                    " but " + in.part_masks.front().name + " is " + std::to_string(size.width) + "x" +
                                    std::to_string(size.height));
    }
  }
  const ImageIndex index = indexCloud(cloud, in.camera, size.width, size.height, in.scene_name, in.part_masks.front().name);
  for (const NamedMask* m : all) checkMaskHasData(*m, index);
  out.counts["scene_valid_points"] = static_cast<long long>(countValid(cloud));
  timer.mark("index");

  // --- masks (OpenCV) --------------------------------------------------------
  const cv::Mat1b unreliable = unreliableDepthPixels(index.depth, cfg.edge_depth_jump);
  std::optional<cv::Mat1b> object_mask;
  if (in.object_mask) {
    object_mask = cleanOrThrow(*in.object_mask, unreliable, cfg);
    out.counts["object_mask_pixels"] = cv::countNonZero(*object_mask);
  }
  std::vector<cv::Mat1b> part_masks;
  for (const NamedMask& m : in.part_masks) {
    NamedMask restricted = m;
    if (object_mask) {
      cv::Mat1b near_object;
      const int r = cfg.object_mask_dilation;
      cv::dilate(in.object_mask->mask, near_object,
                 cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1)));
      restricted.mask = m.mask & near_object;
      if (cv::countNonZero(restricted.mask) == 0) {
        throw InputError(m.name, "part mask does not overlap the object mask " + in.object_mask->name);
      }
    }
    part_masks.push_back(cleanOrThrow(restricted, unreliable, cfg));
    // The part belongs to the object even where the object mask's clean-up
    // dropped it: a pan handle whose thin root lies on depth edges is a
    // separate component, smaller than min_component_fraction of the body.
    if (object_mask) *object_mask |= part_masks.back();
  }
  // One mask with two separate regions (a pot's two handles) is a semantic split.
  if (in.mode == ArmMode::Dual && part_masks.size() == 1) {
    std::vector<cv::Mat1b> comps = connectedComponents(part_masks.front(), cfg.min_component_pixels, 2);
    if (comps.size() == 2 && cv::countNonZero(comps[1]) >= cfg.min_component_fraction * cv::countNonZero(comps[0])) {
      part_masks = std::move(comps);
    }
  }
  long long part_pixels = 0;
  for (const auto& m : part_masks) part_pixels += cv::countNonZero(m);
  out.counts["part_mask_pixels"] = part_pixels;
  timer.mark("masks");

  // --- points in the base frame -----------------------------------------------
  std::vector<Cloud> parts_raw;
  for (const auto& m : part_masks) parts_raw.push_back(selectAndTransform(cloud, pointsInMask(index, cloud, m), T_base_camera));
  Cloud scene_base = voxelDownsample(validTransformed(cloud, T_base_camera), cfg.scene_voxel);
  out.counts["scene_points"] = static_cast<long long>(scene_base.size());
  Cloud object_raw;
  if (object_mask) {
    object_raw = selectAndTransform(cloud, pointsInMask(index, cloud, *object_mask), T_base_camera);
    out.object_from_mask = true;
  }
  timer.mark("points");
  out.table = fitTablePlane(scene_base, cfg);
  timer.mark("table_plane");

  if (!object_mask) {
    // --- object recovery (PCL): table plane, then the cluster holding the part
    Cloud all_parts;
    for (const auto& p : parts_raw) all_parts += p;
    const Cloud above = out.table ? pointsAbove(scene_base, *out.table, cfg.plane_distance) : scene_base;
    out.counts["points_above_table"] = static_cast<long long>(above.size());
    object_raw = clusterAroundPart(above, voxelDownsample(all_parts, cfg.scene_voxel), cfg);
    if (object_raw.empty()) {
      throw InputError(in.part_masks.front().name, "no scene cluster holds the part's points (object recovery failed)");
    }
    object_raw += all_parts;  // the part belongs to the object even where the clustering trimmed it
    timer.mark("object_recovery");
  }
  out.counts["object_points_raw"] = static_cast<long long>(object_raw.size());

  // --- clean-up (PCL) ---------------------------------------------------------
  out.object = cleanPoints(object_raw, cfg.object_points, cfg,
                           in.object_mask ? in.object_mask->name : in.part_masks.front().name, &out.object_dense);
  for (std::size_t i = 0; i < parts_raw.size(); ++i) {
    const std::string& name = in.part_masks[std::min(i, in.part_masks.size() - 1)].name;
    out.parts.push_back(cleanPoints(parts_raw[i], cfg.part_points, cfg, name));
  }
  out.counts["object_points"] = static_cast<long long>(out.object.size());
  long long part_points = 0;
  for (const auto& p : out.parts) part_points += static_cast<long long>(p.size());
  out.counts["part_points"] = part_points;
  out.scene = std::move(scene_base);
  timer.mark("filter");

  // --- dual-arm regions -------------------------------------------------------
  if (in.mode == ArmMode::Dual) {
    out.regions = out.parts.size() == 2 ? semanticRegions(out.parts[0], out.parts[1]) : geometricSplit(out.parts.front());
    timer.mark("regions");
  }
  return out;
}

}  // namespace unidiff
