#pragma once
// Mask clean-up with OpenCV: what a segmenter's mask gets wrong at depth edges
// and in stray blobs.
#include <vector>

#include <opencv2/core.hpp>

#include "unidiff/grounding/grounding_config.hpp"

namespace unidiff {

/// Pixels whose 3x3 neighbourhood spans more than `jump` metres of valid depth
/// (flying pixels at object borders), or whose own depth is invalid.
cv::Mat1b unreliableDepthPixels(const cv::Mat1f& depth, double jump);

/// Connected components (8-connectivity) of `mask`, largest first, each as
/// its own mask; at most `max_components` (0 = all) of at least `min_pixels`.
std::vector<cv::Mat1b> connectedComponents(const cv::Mat1b& mask, int min_pixels = 1, int max_components = 0);

/// Drops unreliable depth pixels, then keeps the connected components that are
/// at least cfg.min_component_pixels and cfg.min_component_fraction of the
/// largest. `max_components` > 0 keeps at most that many (largest first).
cv::Mat1b cleanMask(const cv::Mat1b& mask, const cv::Mat1b& unreliable, const GroundingConfig& cfg,
                    int max_components = 0);

}  // namespace unidiff
