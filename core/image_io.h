// Image and depth I/O.
//
// Depth in memory is always CV_32F in metres, with 0 meaning "no measurement" (the RealSense convention for holes;
// NaN, infinite and negative values read from a file become 0). On disk it is either a float32 TIFF in metres
// (Cornell's d.tiff as rendered by GG-CNN, Jacquard's perfect_depth.tiff, our synthetic scenes) or a 16-bit PNG in
// millimetres (RealSense convention, 0 = hole).
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

#include <grasp/core/camera.h>  // DepthKind

namespace grasp {

// Reads a depth image (.tif/.tiff float metres, .png 16-bit millimetres, or .npy float metres). Throws InputError
// naming the file when it is missing, empty, truncated, not decodable or of an unexpected type.
cv::Mat ReadDepth(const std::filesystem::path& path);
// Writes depth atomically: .tiff as float32 metres, .png as 16-bit millimetres (values above 65.535 m throw).
void WriteDepth(const std::filesystem::path& path, const cv::Mat& depth_m);

// Refuses, before any decoding, an image whose header (PNG's IHDR, a TIFF's first directory) declares more than
// kMaxImageSide pixels a side or kMaxImagePixels in all: a damaged header would otherwise make the decoder allocate
// gigabytes for a file of a few hundred bytes. Other formats, and headers it cannot read, are left to the decoder.
inline constexpr long long kMaxImageSide = 100000, kMaxImagePixels = 100000000;
void CheckDeclaredImageSize(const std::string& bytes, const std::string& where);

// Reads a colour image as 8-bit BGR; throws InputError naming the file on failure.
cv::Mat ReadColor(const std::filesystem::path& path);
// Encodes by extension and writes atomically.
void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image);
// `image` shrunk (INTER_AREA) to `max_width` pixels wide, the aspect kept (at least one row), when it is wider and
// max_width > 0; else `image` itself.
cv::Mat ShrinkToWidth(const cv::Mat& image, int max_width);

}  // namespace grasp
