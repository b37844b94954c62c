#pragma once
#include <filesystem>

#include <opencv2/core.hpp>

namespace unidiff {

/// Reads a mask image with OpenCV as 8-bit, 255 where the file is non-zero
/// (any channel, any depth). Throws InputError naming the file when it is
/// missing or not an image.
cv::Mat1b readMask(const std::filesystem::path& file);

}  // namespace unidiff
