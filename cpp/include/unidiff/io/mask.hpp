#pragma once
#include <filesystem>

#include <opencv2/core.hpp>

namespace unidiff {

/// Reads a mask PNG as 8-bit, 255 where the file is non-zero (any colour
/// channel, any depth; alpha is not the mask). Throws InputError naming the
/// file when it is missing or not a PNG.
cv::Mat1b readMask(const std::filesystem::path& file);

}  // namespace unidiff
