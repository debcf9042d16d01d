#include <grasp/core/image_io.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/npy.h>

namespace grasp {

namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

uint32_t Read(const std::string& b, size_t at, int n, bool big_endian) {
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) {
    const uint32_t byte = static_cast<unsigned char>(b[at + (big_endian ? i : n - 1 - i)]);
    v = (v << 8) | byte;
  }
  return v;
}

cv::Mat DecodeFile(const std::filesystem::path& path, int flags) {
  const std::string bytes = ReadTextFile(path);
  if (bytes.empty()) throw InputError(path.string() + ": file is empty");
  CheckDeclaredImageSize(bytes, path.string());
  std::vector<uchar> buf(bytes.begin(), bytes.end());
  cv::Mat img;
  try {
    img = cv::imdecode(buf, flags);
  } catch (const cv::Exception& e) {
    throw InputError(path.string() + ": cannot decode image: " + e.what());
  }
  if (img.empty()) throw InputError(path.string() + ": cannot decode image (truncated or not an image)");
  return img;
}

}  // namespace

void CheckDeclaredImageSize(const std::string& b, const std::string& where) {
  long long width = -1, height = -1;
  if (b.size() >= 24 && b.compare(0, 8, "\x89PNG\r\n\x1a\n", 8) == 0 && b.compare(12, 4, "IHDR") == 0) {
    width = Read(b, 16, 4, true), height = Read(b, 20, 4, true);
  } else if (b.size() >= 8 && (b.compare(0, 4, "II*\0", 4) == 0 || b.compare(0, 4, "MM\0*", 4) == 0)) {
    const bool be = b[0] == 'M';
    const size_t ifd = Read(b, 4, 4, be);
    if (ifd + 2 > b.size()) return;  // the decoder says the file is cut short
    const size_t n = Read(b, ifd, 2, be);
    for (size_t i = 0; i < n && ifd + 2 + 12 * (i + 1) <= b.size(); ++i) {
      const size_t e = ifd + 2 + 12 * i;
      const uint32_t tag = Read(b, e, 2, be), type = Read(b, e + 2, 2, be);
      if (tag != 256 && tag != 257) continue;  // ImageWidth, ImageLength
      const long long v = type == 3 ? Read(b, e + 8, 2, be) : type == 4 ? Read(b, e + 8, 4, be) : -1;
      (tag == 256 ? width : height) = v;
    }
  }
  if (width < 0 || height < 0) return;
  if (width > kMaxImageSide || height > kMaxImageSide || width * height > kMaxImagePixels)
    throw InputError(where + ": its header declares a " + std::to_string(width) + "x" + std::to_string(height) +
                     " image, beyond " + std::to_string(kMaxImageSide) + " pixels a side or " +
                     std::to_string(kMaxImagePixels / 1000000) + " million pixels (a damaged file?)");
}

cv::Mat ReadDepth(const std::filesystem::path& path) {
  const std::string ext = Lower(path.extension().string());
  if (ext != ".tif" && ext != ".tiff" && ext != ".png" && ext != ".npy")
    throw InputError(path.string() +
                     ": unsupported depth format (expected .tiff float metres, .png 16-bit mm or .npy float metres)");
  cv::Mat raw = ext == ".npy" ? ReadNpy(path) : DecodeFile(path, cv::IMREAD_UNCHANGED);
  if (raw.channels() != 1)
    throw InputError(path.string() + ": depth must have one channel, found " + std::to_string(raw.channels()));
  cv::Mat depth;
  if (ext == ".npy" && raw.depth() != CV_32F && raw.depth() != CV_64F)
    throw InputError(path.string() + ": a depth .npy must hold float metres (give a camera file with its scale)");
  if (ext == ".png") {
    if (raw.depth() != CV_16U) throw InputError(path.string() + ": depth PNG must be 16-bit (millimetres)");
    raw.convertTo(depth, CV_32F, 1e-3);
  } else {
    if (raw.depth() == CV_32F) {
      depth = raw;
    } else if (raw.depth() == CV_64F) {
      raw.convertTo(depth, CV_32F);
    } else if (raw.depth() == CV_16U) {
      raw.convertTo(depth, CV_32F, 1e-3);  // integer TIFFs are millimetres, as from RealSense tools
    } else {
      throw InputError(path.string() + ": depth TIFF must be float32 metres or 16-bit millimetres");
    }
  }
  for (int r = 0; r < depth.rows; ++r) {
    float* p = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c)
      if (!std::isfinite(p[c]) || p[c] < 0) p[c] = 0.f;
  }
  return depth;
}

void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<uchar> buf;
  std::vector<int> params;
  const std::string ext = Lower(path.extension().string());
  if (ext == ".tif" || ext == ".tiff") params = {cv::IMWRITE_TIFF_COMPRESSION, 5 /* LZW */};
  bool ok = false;
  try {
    ok = cv::imencode(ext, image, buf, params);
  } catch (const cv::Exception& e) {
    throw InputError(path.string() + ": cannot encode image: " + e.what());
  }
  if (!ok) throw InputError(path.string() + ": cannot encode image");
  WriteFileAtomic(path, std::string(buf.begin(), buf.end()));
}

void WriteDepth(const std::filesystem::path& path, const cv::Mat& depth_m) {
  CV_Assert(depth_m.type() == CV_32F);
  const std::string ext = Lower(path.extension().string());
  if (ext == ".png") {
    double mx = 0;
    cv::Mat finite = depth_m == depth_m;  // false at NaN
    cv::minMaxLoc(depth_m, nullptr, &mx, nullptr, nullptr, finite);
    if (mx * 1000.0 > 65535.0) throw InputError(path.string() + ": depth above 65.535 m cannot be stored in mm");
    cv::Mat clean = depth_m.clone();
    cv::patchNaNs(clean, 0);  // NaN is a hole; 0 in the RealSense convention
    cv::Mat mm;
    clean.convertTo(mm, CV_16U, 1000.0);
    WriteImageAtomic(path, mm);
  } else if (ext == ".tif" || ext == ".tiff") {
    WriteImageAtomic(path, depth_m);
  } else {
    throw InputError(path.string() + ": depth must be written as .tiff or .png");
  }
}

cv::Mat ReadColor(const std::filesystem::path& path) { return DecodeFile(path, cv::IMREAD_COLOR); }

cv::Mat ShrinkToWidth(const cv::Mat& image, int max_width) {
  if (max_width <= 0 || image.cols <= max_width) return image;
  const double k = static_cast<double>(max_width) / image.cols;
  cv::Mat out;
  cv::resize(image, out, cv::Size(max_width, std::max(1, cvRound(image.rows * k))), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace grasp
