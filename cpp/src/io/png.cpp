#include "unidiff/io/png.hpp"

#include <png.h>

#include <stdexcept>
#include <string>

#include "unidiff/common/error.hpp"
#include "unidiff/io/atomic_write.hpp"

namespace unidiff {
namespace {

// A png_image between begin and finish; frees libpng's state on every path.
struct PngImage {
  png_image image{};
  PngImage() { image.version = PNG_IMAGE_VERSION; }
  ~PngImage() { png_image_free(&image); }
  PngImage(const PngImage&) = delete;
  PngImage& operator=(const PngImage&) = delete;
};

void begin(PngImage& png, const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) throw InputError(name, "file not found");
  if (!png_image_begin_read_from_file(&png.image, name.c_str())) {
    throw InputError(name, std::string("not a readable PNG image (") + png.image.message + ")");
  }
}

cv::Mat finish(PngImage& png, const std::filesystem::path& file, png_uint_32 format) {
  png.image.format = format;
  const int channels = static_cast<int>(PNG_IMAGE_SAMPLE_CHANNELS(format));
  const int depth = (format & PNG_FORMAT_FLAG_LINEAR) ? CV_16U : CV_8U;
  // Zeroed: an alpha channel the format drops is composited onto what the buffer holds (black).
  cv::Mat img = cv::Mat::zeros(static_cast<int>(png.image.height), static_cast<int>(png.image.width),
                               CV_MAKETYPE(depth, channels));
  if (!png_image_finish_read(&png.image, nullptr, img.data, static_cast<png_int_32>(img.step1()), nullptr)) {
    throw InputError(file.string(), std::string("corrupt PNG image (") + png.image.message + ")");
  }
  return img;
}

}  // namespace

cv::Mat readPng(const std::filesystem::path& file) {
  PngImage png;
  begin(png, file);
  // The file's own format (16-bit files come "linear", see the header), with
  // colours in OpenCV's BGR order and palettes expanded.
  png_uint_32 format = png.image.format & ~static_cast<png_uint_32>(PNG_FORMAT_FLAG_COLORMAP);
  if (format & PNG_FORMAT_FLAG_COLOR) format |= PNG_FORMAT_FLAG_BGR;
  return finish(png, file, format);
}

cv::Mat3b readPngColour(const std::filesystem::path& file) {
  PngImage png;
  begin(png, file);
  return finish(png, file, PNG_FORMAT_BGR);
}

void writePngAtomic(const std::filesystem::path& file, const cv::Mat& image) {
  if (image.depth() != CV_8U || !(image.channels() == 1 || image.channels() == 3 || image.channels() == 4)) {
    throw std::invalid_argument("writePngAtomic: an 8-bit image of 1, 3 or 4 channels is written");
  }
  writeAtomically(file, [&](const std::filesystem::path& tmp) {
    PngImage png;
    png.image.width = static_cast<png_uint_32>(image.cols);
    png.image.height = static_cast<png_uint_32>(image.rows);
    png.image.format = image.channels() == 1 ? PNG_FORMAT_GRAY : image.channels() == 3 ? PNG_FORMAT_BGR : PNG_FORMAT_BGRA;
    return png_image_write_to_file(&png.image, tmp.string().c_str(), 0, image.data,
                                   static_cast<png_int_32>(image.step1()), nullptr) != 0;
  });
}

}  // namespace unidiff
