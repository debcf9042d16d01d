// Recordings and poses of the calibration tools (importers.h): Koide's, ViSP's and 3DV's layouts; their camera
// files are read in camera_importers.cc.
#include <grasp/calibrate/importers.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <regex>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include <grasp/core/camera_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/core/text.h>

namespace grasp::calibrate {

Eigen::Isometry3d ReadVispPose(const std::filesystem::path& yaml) {
  return VispPoseFromText(ReadTextFile(yaml), yaml.string());
}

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
  const auto v = LeadingNumbers(cleaned, ",");
  if (v.size() != 6)
    throw InputError(w + ": expected 6 numbers [tx ty tz thetaux thetauy thetauz], got " + std::to_string(v.size()));
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d tu(v[3], v[4], v[5]);
  if (tu.norm() > 1e-15) t.linear() = Eigen::AngleAxisd(tu.norm(), tu.normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  return t;
}

Eigen::Isometry3d ReadMatrixText(const std::filesystem::path& file) {
  return MatrixFromText(ReadTextFile(file), file.string());
}

Eigen::Isometry3d MatrixFromText(const std::string& text, const std::string& w) {
  const auto v = LeadingNumbers(text, ",");
  if (v.size() != 16) throw InputError(w + ": expected a 4x4 matrix (16 numbers), got " + std::to_string(v.size()));
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) j.push_back({v[4 * r], v[4 * r + 1], v[4 * r + 2], v[4 * r + 3]});
  return MatrixFromJson(j, w);
}

Recording ImportKoide(const std::filesystem::path& dir, const CameraFile& camera, const MarkerSpec& marker) {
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
    if (!std::filesystem::exists(dir / v.image))
      throw InputError((dir / file).string() + ": its image " + v.image + " is missing");
    r.views.push_back(v);
  }
  return r;
}

Recording ImportVisp(const std::filesystem::path& dir, const CameraFile& camera, const MarkerSpec& marker,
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
    if (!std::filesystem::exists(dir / v.image))
      throw InputError((dir / pose).string() + ": its image " + v.image + " is missing");
    r.views.push_back(v);
  }
  if (r.views.empty()) throw InputError(dir.string() + ": no franka_pose_rPe_N.yaml files");
  return r;
}

Eigen::Isometry3d ReadOpen3dvPose(const std::filesystem::path& pose_txt) {
  return Open3dvPoseFromText(ReadTextFile(pose_txt), pose_txt.string());
}

Eigen::Isometry3d Open3dvPoseFromText(const std::string& text, const std::string& w) {
  const auto v = LeadingNumbers(text, ",");
  if (v.size() != 6)
    throw InputError(w + ": expected Rx Ry Rz (deg) X Y Z (mm), 6 numbers, got " + std::to_string(v.size()));
  const double d = kPi / 180;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() =
      (Eigen::AngleAxisd(v[2] * d, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(v[1] * d, Eigen::Vector3d::UnitY()) *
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
  if (s == "json") return CameraFileFormat::kJson;
  throw InputError(where + ": the camera file format must be ros, opencv, visp or json, got \"" + s + "\"");
}

CameraFileFormat CameraFileFormatOf(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".json") return CameraFileFormat::kJson;
  if (ext == ".yaml" || ext == ".yml") return CameraFileFormat::kRos;
  if (ext == ".xml") return CameraFileFormat::kVisp;
  return CameraFileFormat::kOpenCv;
}

CameraFile ReadCamera(const std::filesystem::path& file, CameraFileFormat format) {
  switch (format) {
    case CameraFileFormat::kRos:
      return ReadRosCameraInfo(file);
    case CameraFileFormat::kOpenCv:
      return ReadOpenCvCamera(file);
    case CameraFileFormat::kVisp:
      return ReadVispCamera(file);
    case CameraFileFormat::kJson:
      break;
  }
  CameraFile c;
  c.intrinsics = LoadIntrinsics(file);
  return c;
}

CameraFile ReadCamera(const std::filesystem::path& file, const std::string& format, const std::string& format_option) {
  return ReadCamera(file,
                    format.empty() ? CameraFileFormatOf(file) : CameraFileFormatFromString(format, format_option));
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
    const CameraFile cam = ReadCamera(*o.camera, o.camera_format);
    r = o.layout == RecordingLayout::kKoide ? ImportKoide(o.dir, cam, o.marker)
                                            : ImportVisp(o.dir, cam, o.marker, o.setup);
  }
  MakeImagePathsAbsolute(&r);
  return r;
}

}  // namespace grasp::calibrate
