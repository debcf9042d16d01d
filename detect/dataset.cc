#include <grasp/detect/dataset.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <set>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/detect/dataset_io.h>

namespace grasp {

namespace fs = std::filesystem;

const Sample* Dataset::Find(const std::string& id) const {
  auto it = std::lower_bound(samples.begin(), samples.end(), id,
                             [](const Sample& s, const std::string& v) { return s.id < v; });
  return it != samples.end() && it->id == id ? &*it : nullptr;
}

cv::Mat LoadSampleDepth(const Sample& s) {
  if (!s.depth_path.empty()) return ReadDepth(s.depth_path);
  if (s.rgb_only) {  // a kind without depth: every pixel "no measurement", at the colour image's size
    const cv::Mat bgr = ReadColor(s.rgb_path);
    return cv::Mat(bgr.size(), CV_32F, cv::Scalar(0));
  }
  if (!s.cloud_path.empty()) return ReadCornellPointCloudAsRange(s.cloud_path);
  throw InputError("sample " + s.id + ": no depth image or point cloud");
}

namespace {

// Every regular file below `dir`, sorted, so that loading does not depend on the file system's order.
std::vector<fs::path> SortedFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir, fs::directory_options::follow_directory_symlink))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

void Finish(Dataset& ds, std::map<std::string, Sample>& by_id) {
  for (auto& [id, s] : by_id) {
    if (!s.complete()) {
      std::string what;
      if (!s.has_rgb()) what += " colour image";
      if (!s.has_depth() && !s.rgb_only) what += " depth image";
      if (s.positives.empty()) what += " positive rectangle";
      const fs::path where = !s.pos_path.empty() ? s.pos_path : (!s.rgb_path.empty() ? s.rgb_path : ds.root);
      ds.warnings.push_back({where.string(), 0, "sample " + id + " incomplete (missing:" + what + "); not used"});
      ds.incomplete.push_back(std::move(s));
    } else {
      ds.samples.push_back(std::move(s));
    }
  }
}

}  // namespace

Dataset LoadCornell(const fs::path& dir, const CornellOptions& opt) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": dataset folder does not exist");
  Dataset ds;
  ds.format = "cornell";
  ds.root = dir;
  static const std::regex kName(R"(pcd(\d{4})(r\.png|d\.tiff|d\.tif|d\.png|cpos\.txt|cneg\.txt|\.txt))");
  std::map<std::string, Sample> by_id;
  const std::vector<fs::path> files = SortedFiles(dir);
  for (const fs::path& p : files) {
    std::smatch m;
    const std::string name = p.filename().string();
    if (!std::regex_match(name, m, kName)) continue;
    const std::string id = "pcd" + m[1].str();
    Sample& s = by_id[id];
    s.id = id;
    const std::string kind = m[2].str();
    if (kind == "r.png") {
      s.rgb_path = p;
    } else if (kind == "d.tiff" || kind == "d.tif") {
      s.depth_path = p;
    } else if (kind == "d.png") {
      if (s.depth_path.empty()) s.depth_path = p;  // the TIFF wins when both exist
    } else if (kind == ".txt") {
      s.cloud_path = p;
    } else {
      RectFileResult r = ReadCornellRectFile(p);
      ds.warnings.insert(ds.warnings.end(), r.warnings.begin(), r.warnings.end());
      ds.rects_read += static_cast<int>(r.rects.size());
      ds.rects_skipped += r.skipped;
      if (kind == "cpos.txt") {
        s.pos_path = p;
        s.positives = std::move(r.rects);
      } else {
        s.neg_path = p;
        s.negatives = std::move(r.rects);
      }
    }
  }
  if (by_id.empty()) throw InputError(dir.string() + ": no pcdXXXX files found (Cornell layout expected)");

  // Depth kind: scene.json (synthetic scenes) declares it; Cornell's own data is a range image.
  ds.depth_kind = DepthKind::kRange;
  const fs::path scene = dir / "scene.json";
  if (fs::exists(scene)) ds.depth_kind = SceneDepthKind(scene);
  if (opt.depth_kind) ds.depth_kind = *opt.depth_kind;

  // Object ids.
  std::optional<fs::path> zpath = opt.object_ids_path;
  if (!zpath) {
    if (fs::exists(dir / "z.txt"))
      zpath = dir / "z.txt";
    else if (fs::exists(dir.parent_path() / "z.txt"))
      zpath = dir.parent_path() / "z.txt";
  }
  if (zpath) {
    const auto ids = ReadCornellObjectIds(*zpath, &ds.warnings);
    for (auto& [id, s] : by_id) {
      auto it = ids.find(std::stoi(id.substr(3)));
      if (it != ids.end()) s.object_id = it->second;
    }
  }
  Finish(ds, by_id);
  if (zpath) {
    for (const Sample& s : ds.samples)
      if (s.object_id < 0)
        ds.warnings.push_back({zpath->string(), 0, "no object id for " + s.id + "; object-wise splits will refuse"});
  }
  return ds;
}

Dataset LoadJacquard(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": dataset folder does not exist");
  Dataset ds;
  ds.format = "jacquard";
  ds.root = dir;
  ds.depth_kind = DepthKind::kZ;
  static const std::regex kName(R"((\d+_[^/]+)_(RGB\.png|perfect_depth\.tiff|grasps\.txt))");
  std::map<std::string, Sample> by_id;
  std::map<std::string, int> object_index;
  const std::vector<fs::path> files = SortedFiles(dir);
  for (const fs::path& p : files) {
    std::smatch m;
    const std::string name = p.filename().string();
    if (!std::regex_match(name, m, kName)) continue;
    const std::string id = m[1].str();
    Sample& s = by_id[id];
    s.id = id;
    const std::string object = id.substr(id.find('_') + 1);
    auto it = object_index.emplace(object, static_cast<int>(object_index.size())).first;
    s.object_id = it->second;
    const std::string kind = m[2].str();
    if (kind == "RGB.png") {
      s.rgb_path = p;
    } else if (kind == "perfect_depth.tiff") {
      s.depth_path = p;
    } else {
      RectFileResult r = ReadJacquardGraspFile(p);
      ds.warnings.insert(ds.warnings.end(), r.warnings.begin(), r.warnings.end());
      ds.rects_read += static_cast<int>(r.rects.size());
      ds.rects_skipped += r.skipped;
      s.pos_path = p;
      s.positives = std::move(r.rects);
    }
  }
  if (by_id.empty()) throw InputError(dir.string() + ": no Jacquard files (*_RGB.png, *_grasps.txt) found");
  Finish(ds, by_id);
  return ds;
}

namespace {

// The supplement's layout: annotations/ and images/ holding pcdXXXXr_preprocessed_K files.
bool IsSupplementLayout(const fs::path& dir) {
  if (!fs::is_directory(dir / "annotations") || !fs::is_directory(dir / "images")) return false;
  static const std::regex kName(R"(pcd\d{4}r_preprocessed_\d+\.txt)");
  for (const auto& e : fs::directory_iterator(dir / "annotations"))
    if (std::regex_match(e.path().filename().string(), kName)) return true;
  return false;
}

}  // namespace
Dataset LoadCornellSupplement(const fs::path& dir, const CornellOptions& opt) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": dataset folder does not exist");
  if (!IsSupplementLayout(dir))
    throw InputError(dir.string() +
                     ": no annotations/pcdXXXXr_preprocessed_K.txt with images/ beside it "
                     "(Cornell supplement layout expected)");
  Dataset ds;
  ds.format = "cornell_supplement";
  ds.root = dir;
  ds.depth_kind = DepthKind::kUnknown;
  static const std::regex kName(R"(pcd(\d{4})r_preprocessed_(\d+)\.(txt|png))");
  std::map<std::string, Sample> by_id;
  for (const char* sub : {"annotations", "images"}) {
    for (const fs::path& p : SortedFiles(dir / sub)) {
      std::smatch m;
      const std::string name = p.filename().string();
      if (!std::regex_match(name, m, kName)) continue;
      const bool label = m[3].str() == "txt";
      if (label != (std::string(sub) == "annotations")) continue;
      const std::string id = "pcd" + m[1].str() + "_v" + m[2].str();
      Sample& s = by_id[id];
      s.id = id;
      s.image_number = std::stoi(m[1].str());
      s.rgb_only = true;
      s.pixel_scale = kSupplementPixelScale;
      if (!label) {
        s.rgb_path = p;
        continue;
      }
      RectFileResult r = ReadSupplementAnnotationFile(p);
      ds.warnings.insert(ds.warnings.end(), r.warnings.begin(), r.warnings.end());
      ds.rects_read += static_cast<int>(r.rects.size());
      s.pos_path = p;
      s.positives = std::move(r.rects);
    }
  }
  if (by_id.empty()) throw InputError(dir.string() + ": no supplement views found");
  std::optional<fs::path> zpath = opt.object_ids_path;
  if (!zpath) {
    for (const fs::path& c : {dir / "z.txt", dir.parent_path() / "z.txt", dir.parent_path() / "cornell" / "z.txt"})
      if (fs::exists(c)) {
        zpath = c;
        break;
      }
  }
  if (zpath) {
    const auto ids = ReadCornellObjectIds(*zpath, &ds.warnings);
    for (auto& [id, s] : by_id) {
      auto it = ids.find(s.image_number);
      if (it != ids.end()) s.object_id = it->second;
    }
  } else {
    ds.warnings.push_back({dir.string(), 0, "no z.txt found (folder, parent, ../cornell/): no object ids"});
  }
  Finish(ds, by_id);
  if (zpath)
    for (const Sample& s : ds.samples)
      if (s.object_id < 0)
        ds.warnings.push_back({zpath->string(), 0, "no object id for " + s.id + "; object-wise splits will refuse"});
  return ds;
}

cv::Mat NoImageMask(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("NoImageMask: a CV_8UC3 image is expected");
  cv::Mat black;
  cv::inRange(bgr, cv::Scalar(0, 0, 0), cv::Scalar(0, 0, 0), black);  // 255 where exactly black
  // Flood the black pixels reachable from the border: those are the fill; black inside the picture stays picture.
  cv::Mat mask(bgr.rows + 2, bgr.cols + 2, CV_8U, cv::Scalar(0));
  cv::Mat inner = mask(cv::Rect(1, 1, bgr.cols, bgr.rows));
  cv::Mat not_black = 255 - black;
  not_black.copyTo(inner);  // floodFill stops at non-zero mask pixels
  cv::Mat canvas(bgr.rows, bgr.cols, CV_8U, cv::Scalar(0));
  auto seed = [&](int x, int y) {
    if (black.at<uchar>(y, x) && !(mask.at<uchar>(y + 1, x + 1)))
      cv::floodFill(canvas, mask, cv::Point(x, y), cv::Scalar(255), nullptr, cv::Scalar(), cv::Scalar(),
                    4 | cv::FLOODFILL_MASK_ONLY | (128 << 8));
  };
  for (int x = 0; x < bgr.cols; ++x) seed(x, 0), seed(x, bgr.rows - 1);
  for (int y = 0; y < bgr.rows; ++y) seed(0, y), seed(bgr.cols - 1, y);
  cv::Mat out = (inner == 128);
  return out;
}

std::string ToString(DatasetKind k) {
  switch (k) {
    case DatasetKind::kAuto:
      return "auto";
    case DatasetKind::kCornell:
      return "cornell";
    case DatasetKind::kCornellSupplement:
      return "cornell_supplement";
    case DatasetKind::kJacquard:
      return "jacquard";
  }
  return "auto";
}

DatasetKind DatasetKindFromString(const std::string& s) {
  for (DatasetKind k :
       {DatasetKind::kAuto, DatasetKind::kCornell, DatasetKind::kCornellSupplement, DatasetKind::kJacquard})
    if (ToString(k) == s) return k;
  throw InputError("dataset kind \"" + s + "\" is not one of auto, cornell, cornell_supplement, jacquard");
}

Dataset LoadDatasetOfKind(const fs::path& dir, DatasetKind kind) {
  switch (kind) {
    case DatasetKind::kCornellSupplement:
      return LoadCornellSupplement(dir);
    case DatasetKind::kCornell:
      return LoadCornell(dir);
    case DatasetKind::kJacquard:
      return LoadJacquard(dir);
    case DatasetKind::kAuto:
      break;
  }
  return LoadDataset(dir);
}

Dataset LoadDataset(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": dataset folder does not exist");
  if (IsSupplementLayout(dir)) return LoadCornellSupplement(dir);
  for (const auto& e : fs::recursive_directory_iterator(dir, fs::directory_options::follow_directory_symlink)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("pcd", 0) == 0) return LoadCornell(dir);
    if (n.size() > 8 && n.compare(n.size() - 8, 8, "_RGB.png") == 0) return LoadJacquard(dir);
  }
  throw InputError(dir.string() + ": neither Cornell (pcdXXXX*) nor Jacquard (*_RGB.png) files found");
}

std::string DescribeLoadedDataset(const Dataset& ds) {
  std::ostringstream o;
  o << ds.root.string() << ": " << ds.samples.size() << " complete samples (" << ds.incomplete.size()
    << " incomplete), " << ds.rects_read << " rectangles read, " << ds.rects_skipped << " skipped; depth kind "
    << ToString(ds.depth_kind);
  return o.str();
}

std::string FormatDatasetCounts(const Dataset& ds, const std::map<int, int>& samples_per_object, bool images_checked,
                                size_t images_failed) {
  std::ostringstream o;
  o << "dataset " << ds.root.string() << " (" << ds.format << ", depth "
    << (ds.format == "cornell_supplement" ? std::string("none: RGB only") : ToString(ds.depth_kind)) << ")\n"
    << "  complete samples:   " << ds.samples.size() << "\n"
    << "  incomplete samples: " << ds.incomplete.size() << "\n"
    << "  rectangles read:    " << ds.rects_read << "\n"
    << "  rectangles skipped: " << ds.rects_skipped << "\n"
    << "  warnings:           " << ds.warnings.size() << "\n"
    << "  objects:            " << samples_per_object.size()
    << (samples_per_object.count(-1) ? " (some samples without object id)" : "") << "\n";
  if (images_checked)
    o << "  images decoded:     " << ds.samples.size() - images_failed << " of " << ds.samples.size() << "\n";
  return o.str();
}

int WriteResizedDataset(const Dataset& ds, double factor, const fs::path& out) {
  if (ds.format != "cornell")
    throw InputError(ds.root.string() + ": only a Cornell-layout dataset can be resized (this one is " + ds.format +
                     ")");
  if (!(factor >= 0.1 && factor <= 10)) throw InputError("resize factor must lie in [0.1, 10]");
  CreateOutputFolder(out);
  const auto scaled = [factor](const std::vector<LabelledGrasp>& rects) {
    std::vector<LabelledGrasp> r;
    for (const LabelledGrasp& g : rects) {
      Corners c = g.corners;
      for (Vec2& p : c) p *= factor;
      r.push_back(MakeLabelled(c));
    }
    return r;
  };
  std::ostringstream z;
  int n = 0;
  for (const Sample& s : ds.samples) {
    const cv::Mat bgr = ReadColor(s.rgb_path), depth = LoadSampleDepth(s);
    const cv::Size size(static_cast<int>(std::lround(bgr.cols * factor)),
                        static_cast<int>(std::lround(bgr.rows * factor)));
    cv::Mat bgr2, depth2;
    cv::resize(bgr, bgr2, size, 0, 0, factor < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
    cv::resize(depth, depth2, size, 0, 0, cv::INTER_NEAREST);
    WriteImageAtomic(out / (s.id + "r.png"), bgr2);
    WriteDepth(out / (s.id + "d.tiff"), depth2);
    WriteCornellRectFile(out / (s.id + "cpos.txt"), scaled(s.positives));
    WriteCornellRectFile(out / (s.id + "cneg.txt"), scaled(s.negatives));
    if (s.object_id >= 0) z << s.id.substr(3) << " " << s.object_id << " object_" << s.object_id << " none\n";
    ++n;
  }
  WriteFileAtomic(out / "z.txt", z.str());
  return n;
}

}  // namespace grasp
