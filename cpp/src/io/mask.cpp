#include "unidiff/io/mask.hpp"

#include <opencv2/imgproc.hpp>

#include "unidiff/io/png.hpp"

namespace unidiff {

cv::Mat1b readMask(const std::filesystem::path& file) {
  const cv::Mat img = readPng(file);
  std::vector<cv::Mat> channels;
  cv::split(img, channels);
  if (channels.size() == 4 || channels.size() == 2) channels.pop_back();  // alpha is not the mask
  cv::Mat1b mask(img.rows, img.cols, static_cast<unsigned char>(0));
  for (const cv::Mat& c : channels) {
    cv::Mat1b nz;
    cv::compare(c, 0, nz, cv::CMP_NE);
    mask |= nz;
  }
  return mask;
}

}  // namespace unidiff
