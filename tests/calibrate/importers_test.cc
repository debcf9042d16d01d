#include <grasp/calibrate/importers.h>

#include <gtest/gtest.h>
#include <opencv2/core/persistence.hpp>

#include <grasp/calibrate/hand_eye.h>
#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp::calibrate {
namespace {

const std::filesystem::path kHe = "handeye";

TEST(Importers, SmallFilesAndErrors) {
  test::TempDir dir;
  WriteFileAtomic(dir / "info.yaml",
                  "image_width: 640\nimage_height: 480\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [600, 0, 320, 0, "
                  "601, 240, 0, 0, 1]\ndistortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
                  "  data: [0.1, -0.2, 0.001, 0.002, 0.03]\n");
  const CameraFile c = ReadRosCameraInfo(dir / "info.yaml");
  EXPECT_DOUBLE_EQ(c.intrinsics.fy, 601);
  EXPECT_DOUBLE_EQ((*c.distortion)[4], 0.03);
  WriteFileAtomic(
      dir / "pose.yaml",
      "rows: 6\ncols: 1\ndata:\n  - [0.1]\n  - [-0.2]\n  - [0.3]\n  - [0]\n  - [0]\n  - [1.5707963267948966]\n");
  const Eigen::Isometry3d p = ReadVispPose(dir / "pose.yaml");
  EXPECT_NEAR(p.translation().y(), -0.2, 1e-15);
  EXPECT_NEAR(p.linear()(1, 0), 1.0, 1e-12);  // a quarter turn about z
  WriteFileAtomic(dir / "bad.yaml", "image_width: 640\n");
  EXPECT_THROW(ReadRosCameraInfo(dir / "bad.yaml"), InputError);
  WriteFileAtomic(dir / "m.csv", "1 0 0\n0 1 0 0\n");
  EXPECT_THROW(ReadMatrixText(dir / "m.csv"), InputError);
  EXPECT_THROW(ImportKoide(dir / "missing", c, MarkerSpec{}), InputError);
}

// OpenCV's camera files in its three formats, as cv::FileStorage writes them, read back exactly by the project's
// own parser; a ROS-style block without "!!opencv-matrix" and dt reads too.
TEST(Importers, OpenCvCameraFilesInYamlXmlAndJson) {
  const cv::Mat k = (cv::Mat_<double>(3, 3) << 612.2394409179688, 0, 323.92718505859375, 0, 610.8439331054688,
                     236.01596069335938, 0, 0, 1);
  const cv::Mat d = (cv::Mat_<double>(1, 5) << -0.175929993391037, 0.028741199523210526, 0, 0.00012916199921164662,
                     -0.00028496701270341873);
  for (const char* ext : {".yml", ".xml", ".json"}) {
    SCOPED_TRACE(ext);
    cv::FileStorage fs(ext, cv::FileStorage::WRITE | cv::FileStorage::MEMORY);
    fs << "calibration_time"
       << "Sat Dec 19"
       << "image_width" << 640 << "image_height" << 480 << "camera_matrix" << k << "distortion_coefficients" << d
       << "avg_reprojection_error" << 0.21;
    const CameraFile c = OpenCvCameraFromText(fs.releaseAndGetString(), std::string("camera") + ext);
    EXPECT_EQ(c.intrinsics.width, 640);
    EXPECT_EQ(c.intrinsics.height, 480);
    EXPECT_EQ(c.intrinsics.fx, k.at<double>(0, 0));
    EXPECT_EQ(c.intrinsics.fy, k.at<double>(1, 1));
    EXPECT_EQ(c.intrinsics.cx, k.at<double>(0, 2));
    EXPECT_EQ(c.intrinsics.cy, k.at<double>(1, 2));
    for (int i = 0; i < 5; ++i) EXPECT_EQ(c.DistortionOrZero()[i], d.at<double>(i)) << i;
  }
  const CameraFile ros = OpenCvCameraFromText(
      "# written by hand\nimage_width: 1280\nimage_height: 720\ncamera_matrix:\n  rows: 3\n  cols: 3\n"
      "  data: [698.3, 0.0, 633.0,\n         0.0, 698.3, 369.2, 0.0, 0.0, 1.0]\nrectification_matrix:\n  rows: 3\n"
      "  cols: 3\n  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n",
      "info.yaml");
  EXPECT_DOUBLE_EQ(ros.intrinsics.cy, 369.2);
  EXPECT_EQ(ros.DistortionOrZero()[0], 0.0);
}

// What is wrong, and where: the file, the line (YAML) and the field.
TEST(Importers, OpenCvCameraFileErrorsNameTheFieldAndLine) {
  const auto message = [](const std::string& text) {
    try {
      OpenCvCameraFromText(text, "cam.yml");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(read)");
  };
  const std::string head = "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\n";
  const std::string k =
      "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: d\n   data: [ 600., 0., 320., 0., 600., 240., 0., 0., 1. ]\n";
  EXPECT_EQ(message(head + k), "(read)");
  EXPECT_EQ(message(head), "cam.yml: no camera_matrix");
  EXPECT_NE(
      message(
          head +
          "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   dt: 3d\n   data: [ 1, 2, 3, 4, 5, 6, 7, 8, 9 ]\n")
          .find("cam.yml:5: camera_matrix: must have one channel"),
      std::string::npos);
  EXPECT_NE(message(head + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   data: [ 1, 2, 3 ]\n")
                .find("cam.yml:5: camera_matrix: data must be a list of rows x cols = 9 numbers, got 3"),
            std::string::npos);
  EXPECT_NE(message(head + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 1000000000\n   data: [ 1 ]\n")
                .find("rows and cols must be whole numbers in [1, 16]"),
            std::string::npos);
  EXPECT_NE(message(head + "camera_matrix: !!opencv-matrix\n   rows: 3\n   cols: 3\n   data: [ 1, 2, 3,\n")
                .find("cam.yml:8: camera_matrix.data: the list \"[\" is never closed"),
            std::string::npos);
  EXPECT_NE(message(head + k + "oops\n").find("cam.yml:10: expected \"key: value\""), std::string::npos);
  EXPECT_NE(
      message(
          head + k +
          "distortion_coefficients: !!opencv-matrix\n   rows: 1\n   cols: 5\n   dt: d\n   data: [ 0, 0, nan, 0, 0 ]\n")
          .find("\"nan\" in \"distortion_coefficients.data\" is not a finite number"),
      std::string::npos);
  EXPECT_NE(
      message("%YAML:1.0\nimage_width: 640.5\nimage_height: 480\n" + k).find("image_width must be a whole number"),
      std::string::npos);
  EXPECT_NE(message("<?xml version=\"1.0\"?>\n<camera_matrix/>").find("no <opencv_storage>"), std::string::npos);
  EXPECT_NE(message("{\"camera_matrix\": {\"rows\": 3, \"cols\": 3, \"data\": [1, 2, 3, 4, {}, 6, 7, 8, 9]}}")
                .find("cam.yml: /camera_matrix/data/4: must be a number"),
            std::string::npos);
  EXPECT_NE(message("{\"camera_matrix\": [1, 2").find("cam.yml: not JSON"), std::string::npos);
  // The inputs on which OpenCV 4.6's own YAML parser never returns end here with an error at once.
  EXPECT_NE(message("%YAML:1.\n s:2\nabc-\n ").find("expected \"key: value\""), std::string::npos);
  EXPECT_NE(message(std::string("%YAML:1.5\n   \n   datra_matrix:(!!ce%YAML:1.5\n") + "   \n").find("no camera_matrix"),
            std::string::npos);
}

struct RealCase {
  const char* name;
  std::filesystem::path dir;
  Recording rec;
};

// Leave-one-out residuals of ours and of every OpenCV method on the same views; ours must be no worse than the
// best OpenCV method by more than 5 % + 0.05 px (and the same in millimetres + 0.05 mm).
void CompareWithOpenCv(Recording rec, const std::string& name, int min_views) {
  const auto failed = DetectCorners(&rec);
  const HandEyeProblem p = ProblemFromRecording(rec);
  ASSERT_GE(p.NumViews(), min_views) << name << ": marker found in too few views";
  HandEyeOptions o;
  o.leave_one_out = true;
  o.model_arm_noise = false;  // the real arms' repeatability is not known here
  const HandEyeReport ours = SolveHandEye(p, o);
  ASSERT_TRUE(ours.success) << name << ": " << ours.message;
  ASSERT_TRUE(ours.loo);
  double best_px = INFINITY, best_mm = INFINITY;
  std::string best;
  for (const auto& m : OpenCvMethods()) {
    const LeaveOneOut l =
        LeaveOneOutResiduals(p, [&](const HandEyeProblem& q) { return SolveOpenCv(q, m, CameraFromMarkerPnP(q)); });
    if (std::isfinite(l.rms_px) && l.rms_px < best_px) best_px = l.rms_px, best_mm = l.rms_mm, best = m;
  }
  ASSERT_TRUE(std::isfinite(best_px)) << name;
  std::cout << name << ": " << p.NumViews() << " views, ours LOO " << ours.loo->rms_px << " px / " << ours.loo->rms_mm
            << " mm; best OpenCV (" << best << ") " << best_px << " px / " << best_mm << " mm\n";
  EXPECT_LE(ours.loo->rms_px, best_px * 1.05 + 0.05) << name;
  EXPECT_LE(ours.loo->rms_mm, best_mm * 1.05 + 0.05) << name;
}

TEST(ImportersReal, KoideChessboardEyeInHand) {
  REQUIRE_SHARED_DATA(kHe / "koide_st_handeye_graph");
  const auto base = test::SharedData() / kHe / "koide_st_handeye_graph/calibration_data";
  MarkerSpec m;
  m.kind = MarkerKind::kChessboard;
  m.cols = 9;
  m.rows = 11;
  m.square_m = 0.0202;
  const Recording r = ImportKoide(base / "calib_b", ReadRosCameraInfo(base / "camera_info.yaml"), m);
  EXPECT_GE(r.views.size(), 15u);
  CompareWithOpenCv(r, "koide calib_b (chessboard, eye-in-hand)", 10);
}

TEST(ImportersReal, KoideCharucoEyeInHand) {
  REQUIRE_SHARED_DATA(kHe / "koide_st_handeye_graph");
  const auto base = test::SharedData() / kHe / "koide_st_handeye_graph/calibration_data";
  MarkerSpec m;
  m.kind = MarkerKind::kCharuco;
  m.cols = 5;
  m.rows = 7;
  m.square_m = 0.024;
  m.marker_m = 0.018;
  m.dictionary = "DICT_4X4_250";
  const Recording r = ImportKoide(base / "20231006", ReadRosCameraInfo(base / "20231006_camera_info.yaml"), m);
  CompareWithOpenCv(r, "koide 20231006 (ChArUco, eye-in-hand)", 4);
}

TEST(ImportersReal, VispChessboardEyeInHand) {
  REQUIRE_SHARED_DATA(kHe / "visp_franka");
  const auto dir = test::SharedData() / kHe / "visp_franka/apps/calibration/hand-eye/data-eye-in-hand";
  MarkerSpec m;
  m.kind = MarkerKind::kChessboard;
  m.cols = 9;
  m.rows = 6;
  m.square_m = 0.0236;
  const Recording r = ImportVisp(dir, ReadVispCamera(dir / "franka_camera.xml"), m, HandEyeSetup::kEyeInHand);
  EXPECT_EQ(r.views.size(), 8u);
  CompareWithOpenCv(r, "visp franka (chessboard, eye-in-hand)", 6);
}

TEST(ImportersReal, VispAprilTagEyeToHand) {
  REQUIRE_SHARED_DATA(kHe / "visp_franka");
  const auto dir = test::SharedData() / kHe / "visp_franka/apps/calibration/hand-eye/data-eye-to-hand";
  MarkerSpec m;
  m.kind = MarkerKind::kAprilTag;
  m.square_m = 0.048;
  m.dictionary = "DICT_APRILTAG_36h11";
  const Recording r = ImportVisp(dir, ReadVispCamera(dir / "franka_camera.xml"), m, HandEyeSetup::kEyeToHand);
  CompareWithOpenCv(r, "visp franka (AprilTag, eye-to-hand)", 6);
}

// Open3DV's gzipped layout, decompressed into a temporary folder (never into the shared data).
std::filesystem::path Gunzipped(const std::filesystem::path& src, const test::TempDir& dir) {
  for (const auto& e : std::filesystem::directory_iterator(src)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 7 && name.substr(name.size() - 7) == ".bmp.gz") {
      const std::string cmd =
          "gzip -dc '" + e.path().string() + "' > '" + (dir.path() / name.substr(0, name.size() - 3)).string() + "'";
      if (std::system(cmd.c_str()) != 0) ADD_FAILURE() << cmd;
    } else if (name.size() > 4 && name.substr(name.size() - 4) == ".txt") {
      std::filesystem::copy_file(e.path(), dir.path() / name);
    }
  }
  return dir.path();
}

TEST(ImportersReal, Open3dvCircleGridEyeToHand) {
  REQUIRE_SHARED_DATA(kHe / "open3dv_yaskawa");
  test::TempDir tmp;
  const auto dir = Gunzipped(test::SharedData() / kHe / "open3dv_yaskawa/input_EyeToHand", tmp);
  MarkerSpec m;
  m.kind = MarkerKind::kCirclesAsymmetric;
  m.cols = 7;
  m.rows = 11;
  m.square_m = 0.020;  // the 40 mm of the source is the distance between neighbours in a row (2 s)
  const Recording r = ImportOpen3dv(dir, m, HandEyeSetup::kEyeToHand);
  EXPECT_EQ(r.views.size(), 5u);
  CompareWithOpenCv(r, "open3dv yaskawa (asymmetric circle grid, eye-to-hand)", 4);
}

TEST(ImportersReal, Open3dvCircleGridEyeInHand) {
  REQUIRE_SHARED_DATA(kHe / "open3dv_yaskawa");
  test::TempDir tmp;
  const auto dir = Gunzipped(test::SharedData() / kHe / "open3dv_yaskawa/input_EyeInHand", tmp);
  MarkerSpec m;
  m.kind = MarkerKind::kCirclesAsymmetric;
  m.cols = 7;
  m.rows = 11;
  m.square_m = 0.010;  // 20 mm between neighbours in a row
  const Recording r = ImportOpen3dv(dir, m, HandEyeSetup::kEyeInHand);
  EXPECT_EQ(r.views.size(), 8u);
  CompareWithOpenCv(r, "open3dv yaskawa (asymmetric circle grid, eye-in-hand)", 6);
}

TEST(Importers, ImportRecordingNeedsACameraAndNamesLayouts) {
  test::TempDir dir;
  ImportOptions o;
  o.layout = RecordingLayout::kKoide;
  o.dir = dir.path();
  try {
    ImportRecording(o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();  // no CLI flag in the library
  }
  EXPECT_EQ(RecordingLayoutFromString("open3dv", "format"), RecordingLayout::kOpen3dv);
  EXPECT_EQ(CameraFileFormatFromString("opencv", "camera_format"), CameraFileFormat::kOpenCv);
  EXPECT_THROW(RecordingLayoutFromString("kalibr", "format"), InputError);
  EXPECT_EQ(CameraFileFormatFromString("json", "camera_format"), CameraFileFormat::kJson);
  EXPECT_THROW(CameraFileFormatFromString("yaml", "camera_format"), InputError);
  EXPECT_EQ(CameraFileFormatOf("cam.yml"), CameraFileFormat::kRos);
  EXPECT_EQ(CameraFileFormatOf("cam.xml"), CameraFileFormat::kVisp);
  EXPECT_EQ(CameraFileFormatOf("intrinsics.json"), CameraFileFormat::kJson);
  EXPECT_EQ(CameraFileFormatOf("cam.yaml.gz"), CameraFileFormat::kOpenCv);
  // Image paths come out absolute, resolved against the recording's folder.
  Recording r;
  r.folder = dir.path();
  r.views.resize(1);
  r.views[0].image = "000.png";
  MakeImagePathsAbsolute(&r);
  EXPECT_EQ(std::filesystem::path(r.views[0].image), std::filesystem::absolute(dir.path() / "000.png"));
}
}  // namespace
}  // namespace grasp::calibrate
