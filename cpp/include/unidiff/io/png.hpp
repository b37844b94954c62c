#pragma once
// PNG images read and written with libpng's simplified API. (OpenCV's
// imgcodecs would do the same through libpng, but Debian's build of it links
// GDAL, HDF5 and some 130 further libraries, whose dynamic linking cost every
// start of the binaries about 0.1 s; OpenCV still holds and processes the
// images.)
#include <filesystem>

#include <opencv2/core.hpp>

namespace unidiff {

/// The image as the file stores it: 8 or 16 bits per channel, 1 (grey), 2
/// (grey, alpha), 3 (BGR) or 4 (BGRA) channels; palette images come as their
/// colours. 16-bit values come as stored (libpng's "linear" format), unless
/// the file carries a gAMA or sRGB chunk, which libpng then applies (depth
/// writers such as OpenCV, PIL and this project's write none), or an alpha
/// channel, by which they come multiplied. Throws InputError naming the file
/// when it is missing, not a PNG, or corrupt.
cv::Mat readPng(const std::filesystem::path& file);

/// The image as 8-bit BGR, whatever the file stores (grey expanded, alpha
/// composited onto black, 16-bit values taken as linear and encoded as
/// sRGB). Errors as readPng.
cv::Mat3b readPngColour(const std::filesystem::path& file);

/// Writes an 8-bit 1-, 3- (BGR) or 4-channel (BGRA) image as a PNG whole or
/// not at all (temporary file + rename); InputError naming the file.
void writePngAtomic(const std::filesystem::path& file, const cv::Mat& image);

}  // namespace unidiff
