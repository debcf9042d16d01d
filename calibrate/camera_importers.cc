// Camera files of the calibration tools (importers.h): ROS camera_info YAML, OpenCV's FileStorage YAML/XML/JSON,
// ViSP's camera XML and 3DV's parameter text; recordings and poses are read in importers.cc.
#include <grasp/calibrate/importers.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include <grasp/calibrate/camera_importers_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/core/text.h>

namespace grasp::calibrate {

namespace {

// One number of a file, whole and finite: std::stod's own exceptions (text such as "e", a value beyond a double such
// as 1e999) become an InputError naming the file and the key (found by fuzzing: tests/fuzz_regressions/).
double ParseNumber(const std::string& tok, const std::string& key, const std::string& where) {
  size_t used = 0;
  double v = 0;
  try {
    v = std::stod(tok, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != tok.size() || !std::isfinite(v))
    throw InputError(where + ": \"" + tok + "\" in \"" + key + "\" is not a finite number");
  return v;
}

// An image size: whole pixels in [1, 100000] (as intrinsics files allow), checked before the cast to int.
int ImageSize(double v, const std::string& key, const std::string& where) {
  if (!(v >= 1 && v <= 100000 && v == std::floor(v)))
    throw InputError(where + ": " + key + " must be a whole number of pixels in [1, 100000], got " + std::to_string(v));
  return static_cast<int>(v);
}

// The numbers of a YAML flow list "key: [a, b, ...]" inside the block that starts at `block` (or at top level).
std::vector<double> YamlList(const std::string& text, const std::string& block, const std::string& key,
                             const std::string& where) {
  size_t pos = 0;
  if (!block.empty()) {
    pos = text.find(block + ":");
    if (pos == std::string::npos) throw InputError(where + ": no \"" + block + "\" block");
  }
  const size_t k = text.find(key + ":", pos);
  if (k == std::string::npos) throw InputError(where + ": no \"" + key + "\" under \"" + block + "\"");
  const size_t open = text.find('[', k), close = text.find(']', open);
  if (open == std::string::npos || close == std::string::npos)
    throw InputError(where + ": \"" + key + "\" is not a [list]");
  std::vector<double> v;
  for (const std::string& tok : Tokens(text.substr(open + 1, close - open - 1), ","))
    v.push_back(ParseNumber(tok, key, where));
  return v;
}

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
bool IsNumberChar(char c) { return (c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E'; }

// The run of number characters at `p` after any white space, or "" (p is left after it).
std::string NumberAt(const std::string& text, size_t& p) {
  while (p < text.size() && IsSpace(text[p])) ++p;
  const size_t a = p;
  while (p < text.size() && IsNumberChar(text[p])) ++p;
  return text.substr(a, p - a);
}

// "key: number" at the start of a line (after white space): the first such line's number. (Plain search, not a
// std::regex built per call: the fuzzers ran these readers at a few hundred inputs a second that way.)
double YamlScalar(const std::string& text, const std::string& key, const std::string& where) {
  const std::string pat = key + ":";
  for (size_t k = text.find(pat); k != std::string::npos; k = text.find(pat, k + 1)) {
    size_t b = k;
    while (b > 0 && text[b - 1] != '\n' && IsSpace(text[b - 1])) --b;
    if (b > 0 && text[b - 1] != '\n') continue;  // not at the start of a line
    size_t p = k + pat.size();
    const std::string num = NumberAt(text, p);
    if (!num.empty()) return ParseNumber(num, key, where);
  }
  throw InputError(where + ": no \"" + key + "\"");
}

// "<tag> number </tag>": the first such element's number.
double XmlValue(const std::string& text, const std::string& tag, const std::string& where) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  for (size_t k = text.find(open); k != std::string::npos; k = text.find(open, k + 1)) {
    size_t p = k + open.size();
    const std::string num = NumberAt(text, p);
    while (p < text.size() && IsSpace(text[p])) ++p;
    if (!num.empty() && text.compare(p, close.size(), close) == 0) return ParseNumber(num, tag, where);
  }
  throw InputError(where + ": no <" + tag + ">");
}

}  // namespace

CameraFile ReadRosCameraInfo(const std::filesystem::path& yaml) {
  return RosCameraInfoFromText(ReadTextFile(yaml), yaml.string());
}

CameraFile RosCameraInfoFromText(const std::string& text, const std::string& w) {
  CameraFile c;
  c.intrinsics.width = ImageSize(YamlScalar(text, "image_width", w), "image_width", w);
  c.intrinsics.height = ImageSize(YamlScalar(text, "image_height", w), "image_height", w);
  const auto k = YamlList(text, "camera_matrix", "data", w);
  if (k.size() != 9) throw InputError(w + ": camera_matrix.data needs 9 numbers");
  c.intrinsics.fx = k[0], c.intrinsics.cx = k[2], c.intrinsics.fy = k[4], c.intrinsics.cy = k[5];
  const auto d = YamlList(text, "distortion_coefficients", "data", w);
  if (d.size() < 4 || (d.size() > 5 && d.size() != 8))
    throw InputError(w + ": distortion_coefficients needs 4, 5 or 8 numbers");
  c.distortion.emplace();
  for (size_t i = 0; i < std::min<size_t>(5, d.size()); ++i) (*c.distortion)[i] = d[i];
  c.intrinsics.Check(w);
  return c;
}

// OpenCV's camera files (what cv::FileStorage writes for camera_matrix, distortion_coefficients, image_width and
// image_height, in YAML, XML or JSON), read by the project's own parser rather than cv::FileStorage: OpenCV 4.6's
// YAML parser never returns on some damaged files (found by fuzzing, e.g. "%YAML:1.\n s:2\nabc-\n ": its length
// decides whether it loops), and a reader of calibration files must end on every input.
namespace {

// The fields as written (camera_importers_io.h), and the JSON one's reader there.
using detail::CvCameraFields;
using detail::CvJson;
using detail::CvMatrix;

std::string Unquote(const std::string& s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front())
    return s.substr(1, s.size() - 2);
  return s;
}

// The YAML that cv::FileStorage writes: "%YAML:1.0", "---", top-level "key: value" lines, and matrices as a block
// of indented "rows:", "cols:", "dt:" and "data: [ ... ]" (its list may span lines). Other top-level keys and their
// blocks are skipped whatever they hold.
CvCameraFields CvYaml(const std::string& text, const std::string& w) {
  std::vector<std::string> lines;
  {
    std::istringstream is(text);
    std::string l;
    while (std::getline(is, l)) lines.push_back(l);
  }
  // Drop comments: '#' at the start of a line or after white space (numbers and keys hold none).
  for (std::string& l : lines) {
    for (size_t i = 0; i < l.size(); ++i)
      if (l[i] == '#' && (i == 0 || l[i - 1] == ' ' || l[i - 1] == '\t')) {
        l.resize(i);
        break;
      }
  }
  CvCameraFields f;
  const auto where = [&](size_t i) { return w + ":" + std::to_string(i + 1); };
  // A flow list "[ ... ]" from line i on: its text between the brackets; i is left on its last line. `nested`:
  // a value of a key not read here, which may hold lists in lists, skipped whole.
  const auto flow_list = [&](size_t& i, const std::string& first, const std::string& key, bool nested = false) {
    std::string acc = first;
    const size_t start = i;
    const auto closed = [&] {
      if (!nested) return acc.find(']') != std::string::npos;
      int depth = 0;
      for (char ch : acc) depth += ch == '[' ? 1 : ch == ']' ? -1 : 0;
      return depth <= 0;
    };
    while (!closed()) {
      if (++i >= lines.size()) throw InputError(where(start) + ": " + key + ": the list \"[\" is never closed");
      acc += " " + lines[i];
    }
    if (nested) return std::string();
    const size_t open = acc.find('['), close = acc.find(']');
    if (open == std::string::npos || close < open || !Trim(acc.substr(close + 1)).empty())
      throw InputError(where(start) + ": " + key + ": expected one list \"[ a, b, ... ]\"");
    return acc.substr(open + 1, close - open - 1);
  };
  for (size_t i = 0; i < lines.size(); ++i) {
    const std::string t = Trim(lines[i]);
    if (t.empty() || (i == 0 && t.rfind("%YAML", 0) == 0) || t == "---" || t == "...") continue;
    const bool top = lines[i][0] != ' ' && lines[i][0] != '\t';
    if (!top) continue;  // inside a block of a key not read here
    const size_t colon = t.find(':');
    if (colon == std::string::npos || colon == 0)
      throw InputError(where(i) + ": expected \"key: value\" (an OpenCV camera file in YAML), got \"" +
                       t.substr(0, 40) + "\"");
    const std::string key = Unquote(Trim(t.substr(0, colon))), rest = Trim(t.substr(colon + 1));
    if (key == "image_width" || key == "image_height") {
      (key == "image_width" ? f.width : f.height) = Unquote(rest);
      continue;
    }
    const bool is_k = key == "camera_matrix", is_d = key == "distortion_coefficients";
    if (!is_k && !is_d) {
      if (!rest.empty() && rest[0] == '[') flow_list(i, rest, key, true);  // skipped, but its lines are not keys
      continue;
    }
    if (!rest.empty() && rest != "!!opencv-matrix")
      throw InputError(where(i) + ": " + key + ": expected a matrix block (\"" + key +
                       ": !!opencv-matrix\" and indented rows, cols, dt, data), got \"" + rest.substr(0, 40) + "\"");
    CvMatrix m;
    m.line = static_cast<int>(i + 1);
    bool have_data = false;
    while (i + 1 < lines.size() && (Trim(lines[i + 1]).empty() || lines[i + 1][0] == ' ' || lines[i + 1][0] == '\t')) {
      ++i;
      const std::string s = Trim(lines[i]);
      if (s.empty()) continue;
      const size_t c = s.find(':');
      if (c == std::string::npos || c == 0)
        throw InputError(where(i) + ": " + key + ": expected \"rows:\", \"cols:\", \"dt:\" or \"data:\", got \"" +
                         s.substr(0, 40) + "\"");
      const std::string sub = Trim(s.substr(0, c)), val = Trim(s.substr(c + 1));
      if (sub == "rows")
        m.rows = val;
      else if (sub == "cols")
        m.cols = val;
      else if (sub == "dt")
        m.dt = Unquote(val);
      else if (sub == "data") {
        if (val.empty() || val[0] != '[')
          throw InputError(where(i) + ": " + key + ".data: expected a list \"[ a, b, ... ]\"");
        m.data = Tokens(flow_list(i, val, key + ".data"), ",");
        have_data = true;
      } else if (!val.empty() && val[0] == '[') {
        flow_list(i, val, key + "." + sub, true);
      }
    }
    if (!have_data) m.data.clear();
    (is_k ? f.camera_matrix : f.distortion) = m;
  }
  return f;
}

// The text of the first element <tag ...>text</tag> inside `text`, or nothing.
std::optional<std::string> XmlElement(const std::string& text, const std::string& tag) {
  for (size_t p = text.find("<" + tag); p != std::string::npos; p = text.find("<" + tag, p + 1)) {
    const size_t after = p + 1 + tag.size();
    if (after >= text.size() || (text[after] != '>' && text[after] != ' ' && text[after] != '\t' &&
                                 text[after] != '\n' && text[after] != '\r' && text[after] != '/'))
      continue;  // a longer tag that starts the same
    const size_t gt = text.find('>', after);
    if (gt == std::string::npos) return std::nullopt;
    if (text[gt - 1] == '/') return std::string();  // <tag/>
    const size_t end = text.find("</" + tag, gt + 1);
    if (end == std::string::npos) return std::nullopt;
    return text.substr(gt + 1, end - gt - 1);
  }
  return std::nullopt;
}

CvCameraFields CvXml(std::string text, const std::string& w) {
  // Comments out first: "<!-- <camera_matrix> -->" must not count.
  for (size_t a = text.find("<!--"); a != std::string::npos; a = text.find("<!--", a)) {
    const size_t b = text.find("-->", a + 4);
    if (b == std::string::npos) throw InputError(w + ": an XML comment \"<!--\" is never closed");
    text.erase(a, b + 3 - a);
  }
  const auto storage = XmlElement(text, "opencv_storage");
  if (!storage) throw InputError(w + ": no <opencv_storage> element (an OpenCV camera file in XML)");
  CvCameraFields f;
  if (auto v = XmlElement(*storage, "image_width")) f.width = Trim(*v);
  if (auto v = XmlElement(*storage, "image_height")) f.height = Trim(*v);
  for (const char* key : {"camera_matrix", "distortion_coefficients"}) {
    const auto e = XmlElement(*storage, key);
    if (!e) continue;
    CvMatrix m;
    const auto field = [&](const char* sub) {
      const auto v = XmlElement(*e, sub);
      return v ? Trim(*v) : std::string();
    };
    m.rows = field("rows"), m.cols = field("cols"), m.dt = field("dt");
    if (const auto d = XmlElement(*e, "data")) m.data = Tokens(*d, ",");
    (std::string(key) == "camera_matrix" ? f.camera_matrix : f.distortion) = m;
  }
  return f;
}

// A matrix's numbers, row by row, checked against its declared size and element type.
std::vector<double> CvMatrixValues(const CvMatrix& m, const std::string& key, const std::string& w) {
  const std::string at = w + (m.line ? ":" + std::to_string(m.line) : std::string()) + ": " + key;
  const auto dim = [&](const std::string& s, const char* name) {
    if (s.empty()) throw InputError(at + ": no " + name);
    const double v = ParseNumber(s, key + "." + name, w);
    if (!(v >= 1 && v <= 16 && v == std::floor(v)))
      throw InputError(at + ": rows and cols must be whole numbers in [1, 16], got " + name + " " + s);
    return static_cast<int>(v);
  };
  const int rows = dim(m.rows, "rows"), cols = dim(m.cols, "cols");
  // dt: one element type letter (u c w s i f h d) with no channel count above 1 ("3d" is a 3-channel matrix).
  static const std::string kTypes = "ucwsifhd";
  const std::string& dt = m.dt;
  if (!dt.empty()) {
    const bool one = dt.size() == 1 || (dt.size() == 2 && dt[0] == '1');
    if (dt.size() == 2 && dt[0] >= '2' && dt[0] <= '9')
      throw InputError(at + ": must have one channel (dt \"" + dt + "\")");
    if (!one || kTypes.find(dt.back()) == std::string::npos)
      throw InputError(at + ": dt \"" + dt + "\" is not one of OpenCV's element types (u c w s i f h d)");
  }
  if (m.data.size() != static_cast<size_t>(rows * cols))
    throw InputError(at + ": data must be a list of rows x cols = " + std::to_string(rows * cols) + " numbers, got " +
                     std::to_string(m.data.size()));
  std::vector<double> v;
  for (const std::string& t : m.data) v.push_back(ParseNumber(t, key + ".data", w));
  if (rows != 1 && cols != 1 && key == "distortion_coefficients") throw InputError(at + ": must be a row or a column");
  if (key == "camera_matrix" && (rows != 3 || cols != 3)) throw InputError(at + ": must be 3x3");
  return v;
}

}  // namespace

CameraFile ReadOpenCvCamera(const std::filesystem::path& file) {
  return OpenCvCameraFromText(ReadTextFile(file), file.string());
}

CameraFile OpenCvCameraFromText(const std::string& raw, const std::string& w) {
  std::string text = raw;
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 byte order mark
  if (text.size() >= 2 && static_cast<unsigned char>(text[0]) == 0x1f && static_cast<unsigned char>(text[1]) == 0x8b)
    throw InputError(w + ": a gzip file: decompress it first (gunzip)");
  if (text.find('\0') != std::string::npos) throw InputError(w + ": holds a NUL byte: not a text file");
  const size_t first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) throw InputError(w + ": empty");
  const CvCameraFields f = text[first] == '<' ? CvXml(text, w) : text[first] == '{' ? CvJson(text, w) : CvYaml(text, w);
  if (!f.camera_matrix) throw InputError(w + ": no camera_matrix");
  const std::vector<double> k = CvMatrixValues(*f.camera_matrix, "camera_matrix", w);
  CameraFile c;
  c.intrinsics.fx = k[0], c.intrinsics.cx = k[2], c.intrinsics.fy = k[4], c.intrinsics.cy = k[5];
  if (f.distortion) {
    const std::vector<double> d = CvMatrixValues(*f.distortion, "distortion_coefficients", w);
    c.distortion.emplace();
    for (size_t i = 0; i < std::min<size_t>(5, d.size()); ++i) (*c.distortion)[i] = d[i];
  }
  // A missing size stays 0, which Check() reports by name.
  if (f.width) c.intrinsics.width = ImageSize(ParseNumber(*f.width, "image_width", w), "image_width", w);
  if (f.height) c.intrinsics.height = ImageSize(ParseNumber(*f.height, "image_height", w), "image_height", w);
  c.intrinsics.Check(w);
  return c;
}

CameraFile ReadVispCamera(const std::filesystem::path& xml) {
  return VispCameraFromText(ReadTextFile(xml), xml.string());
}

CameraFile VispCameraFromText(const std::string& text, const std::string& w) {
  CameraFile c;
  c.intrinsics.width = ImageSize(XmlValue(text, "image_width", w), "image_width", w);
  c.intrinsics.height = ImageSize(XmlValue(text, "image_height", w), "image_height", w);
  c.intrinsics.fx = XmlValue(text, "px", w);
  c.intrinsics.fy = XmlValue(text, "py", w);
  c.intrinsics.cx = XmlValue(text, "u0", w);
  c.intrinsics.cy = XmlValue(text, "v0", w);
  // ViSP's perspectiveProjWithDistortion: distorted = undistorted (1 + kud r^2), the plumb bob's k1.
  if (text.find("<kud>") != std::string::npos)
    c.distortion = std::array<double, 5>{XmlValue(text, "kud", w), 0, 0, 0, 0};
  c.intrinsics.Check(w);
  return c;
}

CameraFile ReadOpen3dvParams(const std::filesystem::path& param_txt, int width, int height) {
  return Open3dvParamsFromText(ReadTextFile(param_txt), param_txt.string(), width, height);
}

CameraFile Open3dvParamsFromText(const std::string& text, const std::string& w, int width, int height) {
  const auto v = LeadingNumbers(text, ",");
  if (v.size() < 14)
    throw InputError(w + ": expected fx 0 cx 0 fy cy 0 0 1 k1 k2 p1 p2 k3 (14 numbers), got " +
                     std::to_string(v.size()));
  CameraFile c;
  c.intrinsics = {v[0], v[4], v[2], v[5], width, height};
  c.distortion = std::array<double, 5>{v[9], v[10], v[11], v[12], v[13]};
  c.intrinsics.Check(w);
  return c;
}

}  // namespace grasp::calibrate
