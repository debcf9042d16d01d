// NumPy's .npy files (format versions 1.0, 2.0 and 3.0), as depth cameras' Python tools write them: one array of
// little- or big-endian float32/float64/uint16/int16/uint8/int32 in C order, shape (H, W) or (H, W, 1).
#pragma once

#include <filesystem>
#include <string>

#include <opencv2/core.hpp>

namespace grasp {

// Reads a 2-D (or H x W x 1) array as a single-channel cv::Mat of the file's element type (CV_32F, CV_64F, CV_16U,
// CV_16S, CV_8U, CV_32S). Throws InputError naming the file and what is wrong (not an .npy file, an unsupported
// dtype or shape, Fortran order, a header or data shorter than it says).
cv::Mat ReadNpy(const std::filesystem::path& path);
// The same for a file's bytes already read, `where` naming it in errors; ReadNpy reads through it.
cv::Mat NpyFromBytes(const std::string& bytes, const std::string& where);

// Writes a single-channel CV_32F or CV_64F matrix as a version 1.0 .npy file of shape (H, W), atomically.
void WriteNpy(const std::filesystem::path& path, const cv::Mat& m);

}  // namespace grasp
