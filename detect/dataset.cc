#include <grasp/detect/dataset.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <grasp/core/json_io.h>
#include <grasp/core/math.h>
#include <grasp/detect/polygon.h>

namespace grasp {

namespace fs = std::filesystem;

const Sample* Dataset::Find(const std::string& id) const {
  auto it = std::lower_bound(samples.begin(), samples.end(), id,
                             [](const Sample& s, const std::string& v) { return s.id < v; });
  return it != samples.end() && it->id == id ? &*it : nullptr;
}

namespace {

// Splits on whitespace (or on `sep` when given).
std::vector<std::string> Tokens(const std::string& line, char sep = 0) {
  std::vector<std::string> out;
  if (sep == 0) {
    std::istringstream is(line);
    std::string t;
    while (is >> t) out.push_back(t);
  } else {
    std::string cur;
    for (char c : line) {
      if (c == sep) {
        out.push_back(cur);
        cur.clear();
      } else if (c != '\r' && c != '\n') {
        cur += c;
      }
    }
    out.push_back(cur);
    for (auto& t : out) {  // trim
      t.erase(0, t.find_first_not_of(" \t"));
      t.erase(t.find_last_not_of(" \t") + 1);
    }
  }
  return out;
}

// No image is a million pixels wide: a coordinate beyond is a corrupted line.
constexpr double kMaxPixel = 1e6;

// Parses a whole token as a double; false for garbage. NaN and infinity parse (and are reported by the caller).
bool ParseDouble(const std::string& t, double* v) {
  if (t.empty()) return false;
  char* end = nullptr;
  *v = std::strtod(t.c_str(), &end);
  return end == t.c_str() + t.size();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string cur;
  for (char c : text) {
    if (c == '\n') {
      lines.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  if (!cur.empty()) lines.push_back(cur);
  return lines;
}

bool LooksBinary(const std::string& text) {
  return std::any_of(text.begin(), text.end(), [](char c) {
    const unsigned char u = static_cast<unsigned char>(c);
    return u == 0 || (u < 32 && u != '\n' && u != '\r' && u != '\t');
  });
}

}  // namespace

RectFileResult ReadCornellRectFile(const fs::path& path) { return CornellRectsFromText(ReadTextFile(path), path.string()); }

RectFileResult CornellRectsFromText(const std::string& text, const std::string& file) {
  RectFileResult res;
  if (LooksBinary(text)) {
    res.warnings.push_back({file, 0, "not a text file of \"x y\" lines; no rectangle read"});
    res.skipped = 1;
    return res;
  }
  const std::vector<std::string> lines = Lines(text);
  // Collect (line number, tokens) for non-blank lines; blank lines are ignored like Cornell's own tools do.
  struct Row {
    int line;
    std::vector<std::string> tok;
  };
  std::vector<Row> rows;
  for (size_t i = 0; i < lines.size(); ++i) {
    auto tok = Tokens(lines[i]);
    if (!tok.empty()) rows.push_back({static_cast<int>(i + 1), tok});
  }
  if (rows.empty()) {
    res.warnings.push_back({file, 0, "file is empty; no rectangle read"});
    return res;
  }
  const size_t full = rows.size() / 4 * 4;
  for (size_t i = 0; i < full; i += 4) {
    Corners c;
    std::string problem;
    int bad_line = rows[i].line;
    for (int k = 0; k < 4 && problem.empty(); ++k) {
      const Row& r = rows[i + k];
      double x = 0, y = 0;
      if (r.tok.size() != 2 || !ParseDouble(r.tok[0], &x) || !ParseDouble(r.tok[1], &y)) {
        problem = "expected two numbers \"x y\"";
        bad_line = r.line;
      } else if (!std::isfinite(x) || !std::isfinite(y)) {
        problem = "coordinate is NaN or infinite";
        bad_line = r.line;
      } else if (std::abs(x) > kMaxPixel || std::abs(y) > kMaxPixel) {
        problem = "coordinate beyond a million pixels";
        bad_line = r.line;
      } else {
        c[k] = Vec2(x, y);
      }
    }
    if (problem.empty()) {
      const double area = std::fabs(SignedArea(ToPolygon(c)));
      if (!(area > 1e-6)) problem = "degenerate rectangle (zero area)";
    }
    if (!problem.empty()) {
      res.warnings.push_back({file, bad_line,
                              problem + "; rectangle of lines " + std::to_string(rows[i].line) + "-" +
                                  std::to_string(rows[i + 3].line) + " skipped"});
      ++res.skipped;
      continue;
    }
    res.rects.push_back(MakeLabelled(c, rows[i].line));
  }
  if (full != rows.size()) {
    res.warnings.push_back({file, rows[full].line,
                            "truncated: " + std::to_string(rows.size() - full) +
                                " line(s) left over after the last complete rectangle; partial rectangle skipped"});
    ++res.skipped;
  }
  return res;
}

void WriteCornellRectFile(const fs::path& path, const std::vector<LabelledGrasp>& rects) {
  std::ostringstream os;
  os.precision(10);
  for (const auto& r : rects)
    for (const Vec2& p : r.corners) os << p.x() << " " << p.y() << "\n";
  WriteFileAtomic(path, os.str());
}

std::map<int, int> ReadCornellObjectIds(const fs::path& path, std::vector<Warning>* warnings) {
  return CornellObjectIdsFromText(ReadTextFile(path), path.string(), warnings);
}

std::map<int, int> CornellObjectIdsFromText(const std::string& text, const std::string& file,
                                            std::vector<Warning>* warnings) {
  std::map<int, int> ids;
  const std::vector<std::string> lines = Lines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    auto tok = Tokens(lines[i]);
    if (tok.empty()) continue;
    double img = 0, obj = 0;
    if (tok.size() < 2 || !ParseDouble(tok[0], &img) || !ParseDouble(tok[1], &obj) || !std::isfinite(img) ||
        !std::isfinite(obj)) {
      if (warnings)
        warnings->push_back({file, static_cast<int>(i + 1), "expected \"imageId objectId ...\"; skipped"});
      continue;
    }
    // Ids are integers; anything else (3e111, 1.5) would not survive the cast to int (found by fuzzing:
    // tests/fuzz_regressions/cornell_object_ids/).
    const auto is_id = [](double v) { return std::abs(v) <= kJsonAbsurdMagnitude && v == std::floor(v); };
    if (!is_id(img) || !is_id(obj)) {
      if (warnings)
        warnings->push_back({file, static_cast<int>(i + 1),
                             "image and object ids must be integers of magnitude at most 1e9; skipped"});
      continue;
    }
    const int im = static_cast<int>(img), ob = static_cast<int>(obj);
    auto [it, inserted] = ids.emplace(im, ob);
    if (!inserted && it->second != ob)
      throw InputError(file + ":" + std::to_string(i + 1) + ": image " + std::to_string(im) +
                       " is listed with object " + std::to_string(it->second) + " and with object " +
                       std::to_string(ob));
  }
  return ids;
}

cv::Mat ReadCornellPointCloudAsRange(const fs::path& path, int width, int height) {
  return CornellPointCloudFromText(ReadTextFile(path), path.string(), width, height);
}

cv::Mat CornellPointCloudFromText(const std::string& text, const std::string& file, int width, int height) {
  const std::vector<CloudPoint> points = CornellPointCloudPointsFromText(text, file, width, height);
  cv::Mat range(height, width, CV_32F, cv::Scalar(0));
  for (const CloudPoint& p : points)
    range.at<float>(static_cast<int>(p.index / width), static_cast<int>(p.index % width)) = p.range_m;
  return range;
}

std::vector<CloudPoint> CornellPointCloudPointsFromText(const std::string& text, const std::string& file, int width,
                                                        int height) {
  const std::vector<std::string> lines = Lines(text);
  std::vector<CloudPoint> points;
  bool in_data = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    auto tok = Tokens(lines[i]);
    if (tok.empty() || tok[0][0] == '#') continue;
    if (!in_data) {
      if (tok[0] == "DATA") {
        if (tok.size() < 2 || tok[1] != "ascii")
          throw InputError(file + ":" + std::to_string(i + 1) + ": only ASCII point clouds are supported");
        in_data = true;
      }
      continue;
    }
    double x, y, z, index;
    if (tok.size() < 4 || !ParseDouble(tok[0], &x) || !ParseDouble(tok[1], &y) || !ParseDouble(tok[2], &z) ||
        !ParseDouble(tok.back(), &index))
      throw InputError(file + ":" + std::to_string(i + 1) + ": expected \"x y z rgb index\"");
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;  // a hole
    // Compared as a double first: NaN or 1e300 would not survive the cast (tests/fuzz_regressions/cornell_point_cloud/).
    if (!(index >= 0 && index < static_cast<double>(width) * height) || index != std::floor(index))
      throw InputError(file + ":" + std::to_string(i + 1) + ": pixel index " + tok.back() + " is not a pixel of a " +
                       std::to_string(width) + "x" + std::to_string(height) + " image");
    points.push_back({static_cast<long>(index), static_cast<float>(std::sqrt(x * x + y * y + z * z) * 1e-3)});
  }
  if (!in_data) throw InputError(file + ": no DATA line; not a PCD point cloud");
  if (points.empty()) throw InputError(file + ": point cloud holds no valid point");
  return points;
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
  if (fs::exists(scene)) {
    const nlohmann::json j = ReadJsonFile(scene);
    ds.depth_kind = DepthKindFromString(JsonIn(j, scene.string())["depth_kind"].OneOf({"z", "range"}));
  }
  if (opt.depth_kind) ds.depth_kind = *opt.depth_kind;

  // Object ids.
  std::optional<fs::path> zpath = opt.object_ids_path;
  if (!zpath) {
    if (fs::exists(dir / "z.txt")) zpath = dir / "z.txt";
    else if (fs::exists(dir.parent_path() / "z.txt")) zpath = dir.parent_path() / "z.txt";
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

RectFileResult ReadJacquardGraspFile(const fs::path& path) { return JacquardGraspsFromText(ReadTextFile(path), path.string()); }

RectFileResult JacquardGraspsFromText(const std::string& text, const std::string& file) {
  RectFileResult res;
  if (LooksBinary(text)) {
    res.warnings.push_back({file, 0, "not a text file of \"x;y;theta;w;h\" lines; no grasp read"});
    res.skipped = 1;
    return res;
  }
  const auto lines = Lines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    if (Tokens(lines[i]).empty()) continue;
    auto tok = Tokens(lines[i], ';');
    double v[5];
    bool ok = tok.size() == 5;
    // Pixels within a million, theta in degrees within a turn either way, positive sizes.
    for (int k = 0; ok && k < 5; ++k)
      ok = ParseDouble(tok[k], &v[k]) && std::isfinite(v[k]) && std::abs(v[k]) <= (k == 2 ? 360 : kMaxPixel);
    if (ok && !(v[3] > 0 && v[4] > 0)) ok = false;
    if (!ok) {
      res.warnings.push_back({file, static_cast<int>(i + 1),
                              "expected \"x;y;theta;w;h\": pixels within a million, theta within +-360 degrees, "
                              "positive sizes; skipped"});
      ++res.skipped;
      continue;
    }
    GraspRect r;
    r.x = v[0];
    r.y = v[1];
    r.theta = WrapAngle(-v[2] * kPi / 180.0);  // Jacquard: clockwise on screen; ours: counter-clockwise
    r.w = v[3];
    r.h = v[4];
    LabelledGrasp g = MakeLabelled(r);
    g.line = static_cast<int>(i + 1);
    res.rects.push_back(g);
  }
  if (res.rects.empty() && res.skipped == 0) res.warnings.push_back({file, 0, "file is empty"});
  return res;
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

RectFileResult ReadSupplementAnnotationFile(const fs::path& path) {
  return SupplementAnnotationsFromText(ReadTextFile(path), path.string());
}

RectFileResult SupplementAnnotationsFromText(const std::string& text, const std::string& file) {
  RectFileResult res;
  if (LooksBinary(text)) throw InputError(file + ": not a text file of \"cls x_min y_min x_max y_max\" lines");
  const std::vector<std::string> lines = Lines(text);
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::vector<std::string> tok = Tokens(lines[i]);
    if (tok.empty()) continue;
    const std::string at = file + ":" + std::to_string(i + 1) + ": ";
    if (tok.size() != 5)
      throw InputError(at + "expected 5 values \"cls x_min y_min x_max y_max\", found " + std::to_string(tok.size()));
    double v[5];
    static const char* kNames[5] = {"cls", "x_min", "y_min", "x_max", "y_max"};
    for (int k = 0; k < 5; ++k) {
      if (!ParseDouble(tok[k], &v[k])) throw InputError(at + kNames[k] + " \"" + tok[k] + "\" is not a number");
      if (!std::isfinite(v[k])) throw InputError(at + kNames[k] + " is not finite (" + tok[k] + ")");
      if (std::abs(v[k]) > kMaxPixel) throw InputError(at + kNames[k] + " " + tok[k] + " is beyond a million pixels");
    }
    if (v[0] != std::floor(v[0]) || v[0] < 1 || v[0] > 19)
      throw InputError(at + "cls " + tok[0] + " is outside 1...19 (10-degree angle classes)");
    if (!(v[3] > v[1]) || !(v[4] > v[2]))
      throw InputError(at + "inverted or empty box (x_max must exceed x_min and y_max exceed y_min)");
    GraspRect r;
    r.x = 0.5 * (v[1] + v[3]);
    r.y = 0.5 * (v[2] + v[4]);
    r.w = v[3] - v[1];
    r.h = v[4] - v[2];
    r.theta = WrapAngle(((v[0] - 1) * 10.0 - 90.0) * kPi / 180.0);
    LabelledGrasp g = MakeLabelled(r);
    g.line = static_cast<int>(i + 1);
    res.rects.push_back(g);
  }
  if (res.rects.empty()) res.warnings.push_back({file, 0, "file is empty; no rectangle read"});
  return res;
}

Dataset LoadCornellSupplement(const fs::path& dir, const CornellOptions& opt) {
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": dataset folder does not exist");
  if (!IsSupplementLayout(dir))
    throw InputError(dir.string() + ": no annotations/pcdXXXXr_preprocessed_K.txt with images/ beside it "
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
    case DatasetKind::kAuto: return "auto";
    case DatasetKind::kCornell: return "cornell";
    case DatasetKind::kCornellSupplement: return "cornell_supplement";
    case DatasetKind::kJacquard: return "jacquard";
  }
  return "auto";
}

DatasetKind DatasetKindFromString(const std::string& s) {
  for (DatasetKind k : {DatasetKind::kAuto, DatasetKind::kCornell, DatasetKind::kCornellSupplement,
                        DatasetKind::kJacquard})
    if (ToString(k) == s) return k;
  throw InputError("dataset kind \"" + s + "\" is not one of auto, cornell, cornell_supplement, jacquard");
}

Dataset LoadDatasetOfKind(const fs::path& dir, DatasetKind kind) {
  switch (kind) {
    case DatasetKind::kCornellSupplement: return LoadCornellSupplement(dir);
    case DatasetKind::kCornell: return LoadCornell(dir);
    case DatasetKind::kJacquard: return LoadJacquard(dir);
    case DatasetKind::kAuto: break;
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

}  // namespace grasp
