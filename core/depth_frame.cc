// Depth frames read through a camera file (core/camera_file.h): apart from the camera files themselves, which a
// program may read without linking OpenCV's image codecs (grasp plan does).
#include <grasp/core/camera_file.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/core/npy.h>

namespace grasp {
namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

std::string Fmt(double v, const char* f = "%.3g") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

}  // namespace

std::string DepthFrame::Describe() const {
  return stored_as + " x " + Fmt(scale_m_per_unit) + " m" + (scale_assumed ? " (assumed)" : "") + ", median " +
         Fmt(median_depth_m, "%.3f") + " m";
}

DepthFrame ReadDepthFrame(const std::filesystem::path& path, const CameraFile* camera) {
  const std::string where = path.string();
  const std::string ext = Lower(path.extension().string());
  cv::Mat raw;
  if (ext == ".npy") {
    raw = ReadNpy(path);
  } else if (ext == ".png" || ext == ".tif" || ext == ".tiff") {
    std::vector<uchar> bytes;
    const std::string s = ReadTextFile(path);
    CheckDeclaredImageSize(s, where);
    bytes.assign(s.begin(), s.end());
    try {
      raw = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    } catch (const cv::Exception&) {
      raw = cv::Mat();
    }
    if (raw.empty()) throw InputError(where + ": not a decodable image");
  } else {
    throw InputError(where + ": unsupported depth file type (16-bit .png, .tif/.tiff or .npy)");
  }
  if (raw.channels() != 1)
    throw InputError(where + ": depth must have one channel, found " + std::to_string(raw.channels()));
  DepthFrame f;
  const bool integer = raw.depth() == CV_16U || raw.depth() == CV_16S || raw.depth() == CV_8U || raw.depth() == CV_32S;
  if (ext == ".png" && raw.depth() != CV_16U) throw InputError(where + ": a depth PNG must be 16-bit");
  const char* type = raw.depth() == CV_32F   ? "float32"
                     : raw.depth() == CV_64F ? "float64"
                     : raw.depth() == CV_16U ? "uint16"
                     : raw.depth() == CV_16S ? "int16"
                     : raw.depth() == CV_8U  ? "uint8"
                                             : "int32";
  f.stored_as = std::string(type) + " " + (ext == ".tif" ? "tiff" : ext.substr(1));
  if (camera && camera->depth_scale_m_per_unit) {
    f.scale_m_per_unit = *camera->depth_scale_m_per_unit;
  } else {
    f.scale_assumed = true;
    f.scale_m_per_unit = integer ? 0.001 : 1.0;  // integers are millimetres, floats metres
  }
  raw.convertTo(f.depth_m, CV_32F, f.scale_m_per_unit);
  std::vector<double> valid;
  valid.reserve(f.depth_m.total());
  for (int r = 0; r < f.depth_m.rows; ++r) {
    float* p = f.depth_m.ptr<float>(r);
    for (int c = 0; c < f.depth_m.cols; ++c) {
      if (!std::isfinite(p[c]) || p[c] <= 0)
        p[c] = 0.f;
      else
        valid.push_back(p[c]);
    }
  }
  if (camera) {
    const Intrinsics& K = camera->intrinsics;
    if (f.depth_m.cols != K.width || f.depth_m.rows != K.height)
      throw InputError(where + ": the frame is " + std::to_string(f.depth_m.cols) + "x" +
                       std::to_string(f.depth_m.rows) + " but its camera file says " + std::to_string(K.width) + "x" +
                       std::to_string(K.height));
  }
  if (valid.empty()) throw InputError(where + ": no valid depth pixel");
  f.median_depth_m = Median(valid);
  if (f.median_depth_m < kMinMedianDepthM || f.median_depth_m > kMaxMedianDepthM)
    throw InputError(where + ": median valid depth " + Fmt(f.median_depth_m, "%.4g") + " m (read as " + f.stored_as +
                     " x " + Fmt(f.scale_m_per_unit) + " m" + (f.scale_assumed ? ", assumed" : "") + ") is outside " +
                     Fmt(kMinMedianDepthM) + "-" + Fmt(kMaxMedianDepthM) +
                     " m: set the camera file's depth_scale_m_per_unit");
  if (camera && camera->HasDistortion()) f.depth_m = Undistort(f.depth_m, *camera, true);
  return f;
}

cv::Mat Undistort(const cv::Mat& image, const CameraFile& camera, bool is_depth) {
  if (!camera.HasDistortion()) return image;
  const Intrinsics& K = camera.intrinsics;
  // For each pixel of the undistorted image: its normalised ray, distorted by the plumb_bob model, is where the
  // camera recorded it (OpenCV's initUndistortRectifyMap with the same matrix for both, written out).
  cv::Mat map_x(image.size(), CV_32F), map_y(image.size(), CV_32F);
  for (int v = 0; v < image.rows; ++v) {
    for (int u = 0; u < image.cols; ++u) {
      const double ray[3] = {(u - K.cx) / K.fx, (v - K.cy) / K.fy, 1};
      double uv[2];
      camera.ProjectT(ray, uv);
      map_x.at<float>(v, u) = static_cast<float>(uv[0]);
      map_y.at<float>(v, u) = static_cast<float>(uv[1]);
    }
  }
  cv::Mat out;
  cv::remap(image, out, map_x, map_y, is_depth ? cv::INTER_NEAREST : cv::INTER_LINEAR, cv::BORDER_CONSTANT,
            cv::Scalar::all(0));
  return out;
}

}  // namespace grasp
