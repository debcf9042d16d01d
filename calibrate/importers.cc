#include <grasp/calibrate/importers.h>

#include <algorithm>
#include <cmath>
#include <regex>
#include <sstream>

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include <grasp/core/io_util.h>

namespace grasp::calib {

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
  if (open == std::string::npos || close == std::string::npos) throw InputError(where + ": \"" + key + "\" is not a [list]");
  std::string inner = text.substr(open + 1, close - open - 1);
  std::replace(inner.begin(), inner.end(), ',', ' ');
  std::istringstream is(inner);
  std::vector<double> v;
  std::string tok;
  while (is >> tok) v.push_back(ParseNumber(tok, key, where));
  return v;
}

double YamlScalar(const std::string& text, const std::string& key, const std::string& where) {
  const std::regex re("(^|\\n)\\s*" + key + ":\\s*([-+0-9.eE]+)");
  std::smatch m;
  if (!std::regex_search(text, m, re)) throw InputError(where + ": no \"" + key + "\"");
  return ParseNumber(m[2].str(), key, where);
}

double XmlValue(const std::string& text, const std::string& tag, const std::string& where) {
  const std::regex re("<" + tag + ">\\s*([-+0-9.eE]+)\\s*</" + tag + ">");
  std::smatch m;
  if (!std::regex_search(text, m, re)) throw InputError(where + ": no <" + tag + ">");
  return ParseNumber(m[1].str(), tag, where);
}

std::vector<double> Numbers(const std::string& text) {
  std::string t = text;
  std::replace(t.begin(), t.end(), ',', ' ');
  std::istringstream is(t);
  std::vector<double> v;
  double x;
  while (is >> x) v.push_back(x);
  return v;
}

}  // namespace

CameraModel ReadRosCameraInfo(const std::filesystem::path& yaml) {
  return RosCameraInfoFromText(ReadTextFile(yaml), yaml.string());
}

CameraModel RosCameraInfoFromText(const std::string& text, const std::string& w) {
  CameraModel c;
  c.intrinsics.width = ImageSize(YamlScalar(text, "image_width", w), "image_width", w);
  c.intrinsics.height = ImageSize(YamlScalar(text, "image_height", w), "image_height", w);
  const auto k = YamlList(text, "camera_matrix", "data", w);
  if (k.size() != 9) throw InputError(w + ": camera_matrix.data needs 9 numbers");
  c.intrinsics.fx = k[0], c.intrinsics.cx = k[2], c.intrinsics.fy = k[4], c.intrinsics.cy = k[5];
  const auto d = YamlList(text, "distortion_coefficients", "data", w);
  if (d.size() < 4 || (d.size() > 5 && d.size() != 8)) throw InputError(w + ": distortion_coefficients needs 4, 5 or 8 numbers");
  for (size_t i = 0; i < std::min<size_t>(5, d.size()); ++i) c.distortion[i] = d[i];
  c.intrinsics.Check(w);
  return c;
}

CameraModel ReadOpenCvCamera(const std::filesystem::path& file) {
  const std::string w = file.string();
  cv::FileStorage fs;
  try {
    if (!fs.open(file.string(), cv::FileStorage::READ)) throw InputError(w + ": cannot open as an OpenCV camera file");
  } catch (const InputError&) {
    throw;
  } catch (const cv::Exception& e) {
    throw InputError(w + ": not an OpenCV YAML/XML file (" + e.err + ")");
  } catch (const std::exception& e) {
    // Its parser lets std::length_error out of a line such as " : 5" (tests/fuzz_regressions/opencv_camera/).
    throw InputError(w + ": not an OpenCV YAML/XML file (" + std::string(e.what()) + ")");
  }
  // cv::FileStorage throws cv::Exception for a node of another kind than asked (a map or text where numbers are
  // due): each field is read on its own so that the error names it.
  const auto node = [&](const char* key) {
    try {
      return fs.root().isMap() ? fs[key] : cv::FileNode();
    } catch (const cv::Exception& e) {
      throw InputError(w + ": " + key + ": cannot be read (" + e.err + ")");
    }
  };
  const auto matrix = [&](const char* key) {
    cv::Mat m;
    const cv::FileNode n = node(key);
    if (n.empty() || n.isNone()) return m;
    // OpenCV's reader allocates rows x cols before it reads the data (cols: 1e9 took seconds and gigabytes:
    // tests/fuzz_regressions/opencv_camera/): a camera's matrices are small, their data must fill them.
    try {
      if (!n.isMap()) throw InputError(w + ": " + key + ": not a matrix (rows, cols, dt, data)");
      const cv::FileNode rows = n["rows"], cols = n["cols"], data = n["data"];
      if (!rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 1 || static_cast<int>(cols) < 1 ||
          static_cast<int>(rows) > 16 || static_cast<int>(cols) > 16)
        throw InputError(w + ": " + key + ": rows and cols must be whole numbers in [1, 16]");
      if (!data.isSeq() || data.size() != static_cast<size_t>(static_cast<int>(rows) * static_cast<int>(cols)))
        throw InputError(w + ": " + key + ": data must be a list of rows x cols numbers");
      n >> m;
    } catch (const InputError&) {
      throw;
    } catch (const cv::Exception& e) {
      throw InputError(w + ": " + key + ": not a matrix of numbers (" + e.err + ")");
    } catch (const std::exception& e) {
      throw InputError(w + ": " + key + ": not a matrix of numbers (" + e.what() + ")");
    }
    if (!m.empty() && m.channels() != 1) throw InputError(w + ": " + key + ": must have one channel");
    if (!m.empty()) m.convertTo(m, CV_64F);
    return m;
  };
  const auto size = [&](const char* key) {
    const cv::FileNode n = node(key);
    if (n.empty() || n.isNone()) return 0;  // Check() says the size is missing
    if (!n.isInt()) throw InputError(w + ": " + key + ": must be an integer");
    return static_cast<int>(n);
  };
  const cv::Mat k = matrix("camera_matrix"), d = matrix("distortion_coefficients");
  if (k.rows != 3 || k.cols != 3) throw InputError(w + ": no 3x3 camera_matrix");
  CameraModel c;
  c.intrinsics.fx = k.at<double>(0, 0), c.intrinsics.cx = k.at<double>(0, 2);
  c.intrinsics.fy = k.at<double>(1, 1), c.intrinsics.cy = k.at<double>(1, 2);
  c.intrinsics.width = size("image_width");
  c.intrinsics.height = size("image_height");
  if (!d.empty()) {
    if (d.rows != 1 && d.cols != 1) throw InputError(w + ": distortion_coefficients: must be a row or a column");
    for (size_t i = 0; i < std::min<size_t>(5, d.total()); ++i) c.distortion[i] = d.at<double>(static_cast<int>(i));
  }
  c.intrinsics.Check(w);
  return c;
}

CameraModel ReadVispCamera(const std::filesystem::path& xml) { return VispCameraFromText(ReadTextFile(xml), xml.string()); }

CameraModel VispCameraFromText(const std::string& text, const std::string& w) {
  CameraModel c;
  c.intrinsics.width = ImageSize(XmlValue(text, "image_width", w), "image_width", w);
  c.intrinsics.height = ImageSize(XmlValue(text, "image_height", w), "image_height", w);
  c.intrinsics.fx = XmlValue(text, "px", w);
  c.intrinsics.fy = XmlValue(text, "py", w);
  c.intrinsics.cx = XmlValue(text, "u0", w);
  c.intrinsics.cy = XmlValue(text, "v0", w);
  // ViSP's perspectiveProjWithDistortion: distorted = undistorted (1 + kud r^2), the plumb bob's k1.
  if (text.find("<kud>") != std::string::npos) c.distortion[0] = XmlValue(text, "kud", w);
  c.intrinsics.Check(w);
  return c;
}

Eigen::Isometry3d ReadVispPose(const std::filesystem::path& yaml) { return VispPoseFromText(ReadTextFile(yaml), yaml.string()); }

Eigen::Isometry3d VispPoseFromText(const std::string& text, const std::string& w) {
  const size_t d = text.find("data:");
  if (d == std::string::npos) throw InputError(w + ": no \"data:\"");
  std::string rest = text.substr(d + 5);
  for (char& ch : rest)
    if (ch == '[' || ch == ']') ch = ' ';
  // Lines "  - [0.33]": drop the list dashes that start an item.
  std::string cleaned;
  std::istringstream lines(rest);
  std::string line;
  while (std::getline(lines, line)) {
    const size_t p = line.find_first_not_of(" \t");
    if (p != std::string::npos && line[p] == '-' && p + 1 < line.size() && line[p + 1] == ' ') line[p] = ' ';
    cleaned += line + "\n";
  }
  const auto v = Numbers(cleaned);
  if (v.size() != 6) throw InputError(w + ": expected 6 numbers [tx ty tz thetaux thetauy thetauz], got " + std::to_string(v.size()));
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d tu(v[3], v[4], v[5]);
  if (tu.norm() > 1e-15) t.linear() = Eigen::AngleAxisd(tu.norm(), tu.normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return t;
}

Eigen::Isometry3d ReadMatrixText(const std::filesystem::path& file) { return MatrixFromText(ReadTextFile(file), file.string()); }

Eigen::Isometry3d MatrixFromText(const std::string& text, const std::string& w) {
  const auto v = Numbers(text);
  if (v.size() != 16) throw InputError(w + ": expected a 4x4 matrix (16 numbers), got " + std::to_string(v.size()));
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) j.push_back({v[4 * r], v[4 * r + 1], v[4 * r + 2], v[4 * r + 3]});
  return MatrixFromJson(j, w);
}

Recording ImportKoide(const std::filesystem::path& dir, const CameraModel& camera, const MarkerSpec& marker) {
  if (!std::filesystem::is_directory(dir)) throw InputError(dir.string() + ": not a folder");
  std::vector<std::string> stems;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::regex re("^([0-9]+)(_pose)?\\.csv$");
    std::smatch m;
    if (std::regex_match(name, m, re)) stems.push_back(m[1].str() + "|" + name);
  }
  std::sort(stems.begin(), stems.end());
  if (stems.empty()) throw InputError(dir.string() + ": no NNN_pose.csv or NNN.csv pose files");
  Recording r;
  r.setup = HandEyeSetup::kEyeInHand;
  r.marker = marker;
  r.camera = camera;
  r.arm.kind = ArmKind::kGeneric6Dof;
  r.folder = dir;
  for (const auto& s : stems) {
    const std::string id = s.substr(0, s.find('|')), file = s.substr(s.find('|') + 1);
    RecordingView v;
    v.name = id;
    v.base_from_flange = ReadMatrixText(dir / file);
    v.image = id + "_image.jpg";
    if (!std::filesystem::exists(dir / v.image)) throw InputError((dir / file).string() + ": its image " + v.image + " is missing");
    r.views.push_back(v);
  }
  return r;
}

Recording ImportVisp(const std::filesystem::path& dir, const CameraModel& camera, const MarkerSpec& marker,
                     HandEyeSetup setup) {
  if (!std::filesystem::is_directory(dir)) throw InputError(dir.string() + ": not a folder");
  Recording r;
  r.setup = setup;
  r.marker = marker;
  r.camera = camera;
  r.arm.kind = ArmKind::kGeneric6Dof;
  r.folder = dir;
  for (int i = 1; i < 1000; ++i) {
    const std::string pose = "franka_pose_rPe_" + std::to_string(i) + ".yaml";
    if (!std::filesystem::exists(dir / pose)) break;
    RecordingView v;
    v.name = std::to_string(i);
    v.base_from_flange = ReadVispPose(dir / pose);
    v.image = "franka_image-" + std::to_string(i) + ".png";
    if (!std::filesystem::exists(dir / v.image)) throw InputError((dir / pose).string() + ": its image " + v.image + " is missing");
    r.views.push_back(v);
  }
  if (r.views.empty()) throw InputError(dir.string() + ": no franka_pose_rPe_N.yaml files");
  return r;
}

CameraModel ReadOpen3dvParams(const std::filesystem::path& param_txt, int width, int height) {
  return Open3dvParamsFromText(ReadTextFile(param_txt), param_txt.string(), width, height);
}

CameraModel Open3dvParamsFromText(const std::string& text, const std::string& w, int width, int height) {
  const auto v = Numbers(text);
  if (v.size() < 14) throw InputError(w + ": expected fx 0 cx 0 fy cy 0 0 1 k1 k2 p1 p2 k3 (14 numbers), got " +
                                      std::to_string(v.size()));
  CameraModel c;
  c.intrinsics = {v[0], v[4], v[2], v[5], width, height};
  for (int i = 0; i < 5; ++i) c.distortion[i] = v[9 + i];
  c.intrinsics.Check(w);
  return c;
}

Eigen::Isometry3d ReadOpen3dvPose(const std::filesystem::path& pose_txt) {
  return Open3dvPoseFromText(ReadTextFile(pose_txt), pose_txt.string());
}

Eigen::Isometry3d Open3dvPoseFromText(const std::string& text, const std::string& w) {
  const auto v = Numbers(text);
  if (v.size() != 6) throw InputError(w + ": expected Rx Ry Rz (deg) X Y Z (mm), 6 numbers, got " + std::to_string(v.size()));
  const double d = M_PI / 180;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(v[2] * d, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(v[1] * d, Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(v[0] * d, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = Eigen::Vector3d(v[3], v[4], v[5]) * 1e-3;
  return t;
}

Recording ImportOpen3dv(const std::filesystem::path& dir, const MarkerSpec& marker, HandEyeSetup setup) {
  if (!std::filesystem::is_directory(dir)) throw InputError(dir.string() + ": not a folder");
  Recording r;
  r.setup = setup;
  r.marker = marker;
  r.arm.kind = ArmKind::kGeneric6Dof;
  r.folder = dir;
  for (int i = 0; i < 1000; ++i) {
    const std::string pose = "pos" + std::to_string(i) + ".txt";
    if (!std::filesystem::exists(dir / pose)) break;
    RecordingView v;
    v.name = std::to_string(i);
    v.base_from_flange = ReadOpen3dvPose(dir / pose);
    v.image = "pos" + std::to_string(i) + ".bmp";
    if (!std::filesystem::exists(dir / v.image))
      throw InputError((dir / pose).string() + ": its image " + v.image + " is missing (decompress the .bmp.gz)");
    r.views.push_back(v);
  }
  if (r.views.empty()) throw InputError(dir.string() + ": no posN.txt files");
  const cv::Mat first = cv::imread((dir / r.views[0].image).string(), cv::IMREAD_GRAYSCALE);
  if (first.empty()) throw InputError((dir / r.views[0].image).string() + ": cannot read the image");
  r.camera = ReadOpen3dvParams(dir / "param.txt", first.cols, first.rows);
  return r;
}

RecordingLayout RecordingLayoutFromString(const std::string& s, const std::string& where) {
  if (s == "koide") return RecordingLayout::kKoide;
  if (s == "visp") return RecordingLayout::kVisp;
  if (s == "open3dv") return RecordingLayout::kOpen3dv;
  throw InputError(where + ": the layout must be koide, visp or open3dv, got \"" + s + "\"");
}

CameraFileFormat CameraFileFormatFromString(const std::string& s, const std::string& where) {
  if (s == "ros") return CameraFileFormat::kRos;
  if (s == "opencv") return CameraFileFormat::kOpenCv;
  if (s == "visp") return CameraFileFormat::kVisp;
  throw InputError(where + ": the camera file format must be ros, opencv or visp, got \"" + s + "\"");
}

void MakeImagePathsAbsolute(Recording* r) {
  for (auto& v : r->views) v.image = std::filesystem::absolute(r->Resolve(v.image)).string();
}

Recording ImportRecording(const ImportOptions& o) {
  if (o.layout != RecordingLayout::kOpen3dv && !o.camera)
    throw InputError(std::string("import: the camera (intrinsics file) is required for the ") +
                     (o.layout == RecordingLayout::kKoide ? "koide" : "visp") + " layout");
  Recording r;
  if (o.layout == RecordingLayout::kOpen3dv) {
    r = ImportOpen3dv(o.dir, o.marker, o.setup);
  } else {
    const CameraModel cam = o.camera_format == CameraFileFormat::kRos      ? ReadRosCameraInfo(*o.camera)
                            : o.camera_format == CameraFileFormat::kOpenCv ? ReadOpenCvCamera(*o.camera)
                                                                           : ReadVispCamera(*o.camera);
    r = o.layout == RecordingLayout::kKoide ? ImportKoide(o.dir, cam, o.marker)
                                            : ImportVisp(o.dir, cam, o.marker, o.setup);
  }
  MakeImagePathsAbsolute(&r);
  return r;
}

}  // namespace grasp::calib
