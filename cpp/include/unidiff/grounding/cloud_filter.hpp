#pragma once
// Point clean-up with PCL.
#include <vector>

#include "unidiff/common/transform.hpp"
#include "unidiff/io/scene_cloud.hpp"

namespace unidiff {

/// The points of `cloud` at `indices` (finite ones only), mapped by `T_target_source`.
Cloud selectAndTransform(const Cloud& cloud, const std::vector<int>& indices, const Isometry3& T_target_source);
/// All finite points of `cloud`, mapped by `T_target_source`.
Cloud validTransformed(const Cloud& cloud, const Isometry3& T_target_source);

/// PCL StatisticalOutlierRemoval; a cloud smaller than `neighbours` + 1 is returned as is.
Cloud removeStatisticalOutliers(const Cloud& cloud, int neighbours, double std_ratio);

/// PCL VoxelGrid with leaf `leaf` (m).
Cloud voxelDownsample(const Cloud& cloud, double leaf);

/// VoxelGrid with the leaf found by bisection so that the result has at most
/// `target` points and as many as the bisection gets (within 10%). Clouds of
/// at most `target` points are returned as they are.
Cloud voxelDownsampleToCount(const Cloud& cloud, int target);

}  // namespace unidiff
