#include <grasp/core/frame_folder.h>

#include <algorithm>
#include <regex>

#include <opencv2/imgcodecs.hpp>

#include <grasp/core/camera_file_io.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>

namespace grasp {
namespace fs = std::filesystem;
namespace {

bool IsDepthName(const std::string& name, const std::string& ext) {
  if (name.find("depth") == std::string::npos || name.find("heightmap") != std::string::npos) return false;
  return ext == ".png" || ext == ".npy" || ext == ".tif" || ext == ".tiff";
}

// `name` with its (last) "depth" replaced, each extension tried in turn.
fs::path Sibling(const fs::path& depth, const std::string& word, std::initializer_list<const char*> exts) {
  std::string stem = depth.filename().string();
  stem = stem.substr(0, stem.size() - depth.extension().string().size());
  const size_t at = stem.rfind("depth");
  stem.replace(at, 5, word);
  for (const char* e : exts) {
    const fs::path p = depth.parent_path() / (stem + e);
    if (fs::is_regular_file(p)) return p;
  }
  return {};
}

fs::path FindCamera(const fs::path& depth, const fs::path& root) {
  static const std::regex camera_index(R"(-(\d+)\.)");
  std::smatch m;
  const std::string name = depth.filename().string();
  const bool indexed = std::regex_search(name, m, camera_index);
  for (fs::path dir = depth.parent_path();; dir = dir.parent_path()) {
    if (fs::is_regular_file(dir / "intrinsics.json")) return dir / "intrinsics.json";
    if (indexed) {
      const fs::path p = dir / ("intrinsics_camera-" + m[1].str() + ".json");
      if (fs::is_regular_file(p)) return p;
    }
    if (fs::equivalent(dir, root) || dir == dir.parent_path()) break;
  }
  return {};
}

}  // namespace

std::vector<FramePaths> FindFrames(const fs::path& root, const std::optional<fs::path>& camera) {
  if (!fs::is_directory(root)) throw InputError(root.string() + ": not a folder of frames");
  std::vector<FramePaths> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (!IsDepthName(e.path().filename().string(), ext)) continue;
    FramePaths f;
    f.depth = e.path();
    f.color = Sibling(f.depth, "color", {".png", ".jpg"});
    f.mask = Sibling(f.depth, "segmask", {".png"});
    f.camera = camera ? *camera : FindCamera(f.depth, root);
    f.id = fs::relative(f.depth, root).string();
    f.id.resize(f.id.size() - ext.size());
    if (f.camera.empty())
      throw InputError(f.depth.string() +
                       ": no camera file (give one, or put intrinsics.json beside the frame or in a "
                       "folder above it, up to " +
                       root.string() + ")");
    out.push_back(std::move(f));
  }
  if (out.empty()) throw InputError(root.string() + ": no depth image found (a file named *depth*.png/.npy/.tiff)");
  std::sort(out.begin(), out.end(), [](const FramePaths& a, const FramePaths& b) { return a.id < b.id; });
  return out;
}

Frame LoadFrame(const FramePaths& paths) {
  Frame f;
  f.paths = paths;
  f.camera = LoadCameraFile(paths.camera);
  f.depth = ReadDepthFrame(paths.depth, &f.camera);
  const Intrinsics& K = f.camera.intrinsics;
  const auto check_size = [&](const cv::Mat& m, const fs::path& p) {
    if (m.cols != K.width || m.rows != K.height)
      throw InputError(p.string() + ": " + std::to_string(m.cols) + "x" + std::to_string(m.rows) +
                       " but its camera file (" + paths.camera.string() + ") says " + std::to_string(K.width) + "x" +
                       std::to_string(K.height));
  };
  if (!paths.color.empty()) {
    f.bgr = Undistort(ReadColor(paths.color), f.camera, false);
    check_size(f.bgr, paths.color);
  }
  if (!paths.mask.empty()) {
    const std::string bytes = ReadTextFile(paths.mask);
    f.mask = cv::imdecode(std::vector<uchar>(bytes.begin(), bytes.end()), cv::IMREAD_GRAYSCALE);
    if (f.mask.empty()) throw InputError(paths.mask.string() + ": not a decodable mask image");
    f.mask = Undistort(f.mask, f.camera, true);
    check_size(f.mask, paths.mask);
  }
  return f;
}

}  // namespace grasp
