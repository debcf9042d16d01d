// An internal header of camera_importers.cc, not meant for users (they read camera files through importers.h): the
// fields of an OpenCV camera file as written, and the reader of its JSON form (camera_importers_io.cc), which keeps
// the JSON parser out of the YAML and XML readers.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace grasp::calibrate::detail {

struct CvMatrix {
  std::string rows, cols, dt;     // as written
  std::vector<std::string> data;  // the numbers, as written
  int line = 0;                   // where it starts (0: not known)
};
struct CvCameraFields {
  std::optional<std::string> width, height;
  std::optional<CvMatrix> camera_matrix, distortion;
};

// The JSON that cv::FileStorage writes: an object with image_width, image_height and the matrices camera_matrix and
// distortion_coefficients ({"type_id", "rows", "cols", "dt", "data": [...]}), each value kept as its text. Throws
// InputError naming `w` (and the value's pointer) for text that is not JSON or a value of the wrong type.
CvCameraFields CvJson(const std::string& text, const std::string& w);

}  // namespace grasp::calibrate::detail
