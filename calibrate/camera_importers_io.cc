// OpenCV's camera files in JSON (camera_importers_io.h), as cv::FileStorage writes them: each value taken as
// text, so that one parser (camera_importers.cc) checks the numbers of every format.
#include <grasp/calibrate/camera_importers_io.h>

#include <string>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>

namespace grasp::calibrate::detail {

CvCameraFields CvJson(const std::string& text, const std::string& w) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(w + ": not JSON (" + std::string(e.what()) + ")");
  }
  if (!j.is_object()) throw InputError(w + ": expected a JSON object (an OpenCV camera file in JSON)");
  // Each value as text, so that one parser checks every format's numbers.
  const auto scalar = [&](const nlohmann::json& v, const std::string& ptr) {
    if (v.is_number()) return v.dump();
    if (v.is_string()) return v.get<std::string>();
    throw InputError(w + ": " + ptr + ": must be a number");
  };
  CvCameraFields f;
  if (j.contains("image_width")) f.width = scalar(j["image_width"], "/image_width");
  if (j.contains("image_height")) f.height = scalar(j["image_height"], "/image_height");
  for (const char* key : {"camera_matrix", "distortion_coefficients"}) {
    if (!j.contains(key)) continue;
    const nlohmann::json& e = j[key];
    const std::string ptr = std::string("/") + key;
    if (!e.is_object()) throw InputError(w + ": " + ptr + ": must be an object (type_id, rows, cols, dt, data)");
    CvMatrix m;
    if (e.contains("rows")) m.rows = scalar(e["rows"], ptr + "/rows");
    if (e.contains("cols")) m.cols = scalar(e["cols"], ptr + "/cols");
    if (e.contains("dt")) m.dt = scalar(e["dt"], ptr + "/dt");
    if (e.contains("data")) {
      if (!e["data"].is_array()) throw InputError(w + ": " + ptr + "/data: must be a list of numbers");
      for (size_t i = 0; i < e["data"].size(); ++i)
        m.data.push_back(scalar(e["data"][i], ptr + "/data/" + std::to_string(i)));
    }
    (std::string(key) == "camera_matrix" ? f.camera_matrix : f.distortion) = m;
  }
  return f;
}

}  // namespace grasp::calibrate::detail
