// The label files of the datasets dataset.h reads (Cornell's rectangles, object ids and point clouds, Jacquard's
// grasps, the supplement's annotations), from text: each line checked, each problem a Warning naming file and line.
#include <grasp/detect/dataset.h>

#include <cmath>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/core/math.h>
#include <grasp/core/text.h>
#include <grasp/detect/polygon.h>

namespace grasp {

namespace fs = std::filesystem;

namespace {

// No image is a million pixels wide: a coordinate beyond is a corrupted line.
constexpr double kMaxPixel = 1e6;

}  // namespace

RectFileResult ReadCornellRectFile(const fs::path& path) {
  return CornellRectsFromText(ReadTextFile(path), path.string());
}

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
      if (r.tok.size() != 2 || !ParseWholeDouble(r.tok[0], &x) || !ParseWholeDouble(r.tok[1], &y)) {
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
    if (tok.size() < 2 || !ParseWholeDouble(tok[0], &img) || !ParseWholeDouble(tok[1], &obj) || !std::isfinite(img) ||
        !std::isfinite(obj)) {
      if (warnings) warnings->push_back({file, static_cast<int>(i + 1), "expected \"imageId objectId ...\"; skipped"});
      continue;
    }
    // Ids are integers; anything else (3e111, 1.5) would not survive the cast to int (found by fuzzing:
    // tests/fuzz_regressions/cornell_object_ids/).
    const auto is_id = [](double v) { return std::abs(v) <= kJsonAbsurdMagnitude && v == std::floor(v); };
    if (!is_id(img) || !is_id(obj)) {
      if (warnings)
        warnings->push_back(
            {file, static_cast<int>(i + 1), "image and object ids must be integers of magnitude at most 1e9; skipped"});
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
    if (tok.size() < 4 || !ParseWholeDouble(tok[0], &x) || !ParseWholeDouble(tok[1], &y) ||
        !ParseWholeDouble(tok[2], &z) || !ParseWholeDouble(tok.back(), &index))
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

RectFileResult ReadJacquardGraspFile(const fs::path& path) {
  return JacquardGraspsFromText(ReadTextFile(path), path.string());
}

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
    auto tok = Fields(lines[i], ';');
    double v[5];
    bool ok = tok.size() == 5;
    // Pixels within a million, theta in degrees within a turn either way, positive sizes.
    for (int k = 0; ok && k < 5; ++k)
      ok = ParseWholeDouble(tok[k], &v[k]) && std::isfinite(v[k]) && std::abs(v[k]) <= (k == 2 ? 360 : kMaxPixel);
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
      if (!ParseWholeDouble(tok[k], &v[k])) throw InputError(at + kNames[k] + " \"" + tok[k] + "\" is not a number");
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

}  // namespace grasp
