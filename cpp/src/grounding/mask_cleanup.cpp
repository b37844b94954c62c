#include "unidiff/grounding/mask_cleanup.hpp"

#include <algorithm>

#include <opencv2/imgproc.hpp>

namespace unidiff {

cv::Mat1b unreliableDepthPixels(const cv::Mat1f& depth, double jump) {
  cv::Mat1b valid;
  cv::compare(depth, depth, valid, cv::CMP_EQ);  // NaN != NaN
  cv::Mat1f low = depth.clone(), high = depth.clone();
  cv::Mat1b invalid;
  cv::bitwise_not(valid, invalid);
  low.setTo(1e6f, invalid);   // invalid pixels must not lower the neighbourhood minimum
  high.setTo(-1e6f, invalid); // ... nor raise its maximum
  cv::Mat1f nmin, nmax;
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(3, 3));
  cv::erode(low, nmin, kernel, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::dilate(high, nmax, kernel, cv::Point(-1, -1), 1, cv::BORDER_REPLICATE);
  cv::Mat1f span;
  cv::subtract(nmax, nmin, span);
  cv::Mat1b edge, out;
  cv::compare(span, jump, edge, cv::CMP_GT);
  cv::bitwise_or(edge, invalid, out);
  return out;
}

std::vector<cv::Mat1b> connectedComponents(const cv::Mat1b& mask, int min_pixels, int max_components) {
  cv::Mat1i labels, stats;
  cv::Mat1d centroids;
  const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<int> order;
  for (int label = 1; label < n; ++label) {
    if (stats(label, cv::CC_STAT_AREA) >= min_pixels) order.push_back(label);
  }
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return stats(a, cv::CC_STAT_AREA) > stats(b, cv::CC_STAT_AREA); });
  if (max_components > 0 && static_cast<int>(order.size()) > max_components) order.resize(static_cast<std::size_t>(max_components));
  std::vector<cv::Mat1b> out;
  for (int label : order) {
    cv::Mat1b c;
    cv::compare(labels, label, c, cv::CMP_EQ);
    out.push_back(c);
  }
  return out;
}

cv::Mat1b cleanMask(const cv::Mat1b& mask, const cv::Mat1b& unreliable, const GroundingConfig& cfg, int max_components) {
  cv::Mat1b reliable = mask.clone();
  reliable.setTo(0, unreliable);
  const std::vector<cv::Mat1b> comps = connectedComponents(reliable, cfg.min_component_pixels, max_components);
  cv::Mat1b out(mask.size(), static_cast<unsigned char>(0));
  if (comps.empty()) return out;
  const int largest = cv::countNonZero(comps.front());
  for (const cv::Mat1b& c : comps) {
    if (cv::countNonZero(c) < cfg.min_component_fraction * largest) break;  // sorted, largest first
    out |= c;
  }
  return out;
}

}  // namespace unidiff
