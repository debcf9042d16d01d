#include <grasp/core/camera_file.h>

#include <fstream>
#include <functional>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include <grasp/core/camera_file_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/npy.h>
#include "tests/test_util.h"

namespace grasp {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(CameraFile, TodaysIntrinsicsFileIsACameraFileWithDefaults) {
  const CameraFile c = CameraFileFromJson(
      nlohmann::json{{"fx", 600}, {"fy", 601}, {"cx", 320}, {"cy", 240}, {"width", 640}, {"height", 480}}, "k.json");
  EXPECT_DOUBLE_EQ(c.intrinsics.fy, 601);
  EXPECT_FALSE(c.depth_scale_m_per_unit.has_value());
  EXPECT_FALSE(c.HasDistortion());
  EXPECT_EQ(c.depth_kind, DepthKind::kZ);
  EXPECT_EQ(c.source, IntrinsicsSource::kCalibrated);
}

TEST(CameraFile, RoundTripAndErrorsNameTheKey) {
  CameraFile c;
  c.intrinsics = {610, 611, 321, 239, 1280, 720};
  c.distortion = std::array<double, 5>{0.1, -0.2, 0.001, 0.002, 0.03};
  c.depth_scale_m_per_unit = 0.0001;
  c.depth_kind = DepthKind::kRange;
  c.source = IntrinsicsSource::kNominal;
  c.notes["note"] = "bench camera";
  const nlohmann::json j = ToJson(c);
  EXPECT_EQ(j.at("format"), "grasp-camera/1");
  const CameraFile back = CameraFileFromJson(j, "c.json");
  EXPECT_EQ(back.distortion, c.distortion);
  EXPECT_EQ(back.depth_scale_m_per_unit, c.depth_scale_m_per_unit);
  EXPECT_EQ(back.depth_kind, DepthKind::kRange);
  EXPECT_EQ(back.source, IntrinsicsSource::kNominal);
  EXPECT_EQ(back.notes.at("note"), "bench camera");

  const auto with = [&](const char* key, nlohmann::json v) {
    nlohmann::json k = j;
    k[key] = std::move(v);
    return ErrorOf([&] { CameraFileFromJson(k, "cam.json"); });
  };
  EXPECT_NE(with("depth_scale", 0.001).find("cam.json: /depth_scale: unknown key"), std::string::npos);
  EXPECT_NE(with("depth_scale_m_per_unit", -1).find("/depth_scale_m_per_unit"), std::string::npos);
  EXPECT_NE(with("depth_scale_m_per_unit", "mm").find("/depth_scale_m_per_unit"), std::string::npos);
  EXPECT_NE(with("depth_kind", "disparity").find("/depth_kind"), std::string::npos);
  EXPECT_NE(with("intrinsics", "guessed").find("/intrinsics"), std::string::npos);
  EXPECT_NE(with("distortion", nlohmann::json::array({1, 2})).find("/distortion"), std::string::npos);
  EXPECT_NE(with("format", "grasp-camera/9").find("/format"), std::string::npos);
  EXPECT_NE(with("fx", -5).find("fx"), std::string::npos);
}

TEST(CameraFile, ReadsEveryIntrinsicsFileOfTheRealFrames) {
  REQUIRE_SHARED_DATA("rgbd_real");
  int n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(test::SharedData() / "rgbd_real")) {
    const std::string name = e.path().filename().string();
    if (name.rfind("intrinsics", 0) != 0 || e.path().extension() != ".json") continue;
    const CameraFile c = LoadCameraFile(e.path());
    EXPECT_TRUE(c.depth_scale_m_per_unit.has_value()) << e.path();
    EXPECT_GT(c.intrinsics.fx, 400) << e.path();
    EXPECT_FALSE(c.notes.empty()) << e.path();  // each carries its source as a note
    ++n;
  }
  EXPECT_EQ(n, 6);  // two ARC cameras, one each elsewhere
}

TEST(DepthFrame, ScalesUnitsAndRejectsAWrongScale) {
  test::TempDir dir;
  cv::Mat mm(48, 64, CV_16U, cv::Scalar(450));  // a table 0.45 m away, in mm
  mm(cv::Rect(0, 0, 8, 8)).setTo(0);            // a hole
  cv::imwrite((dir.path() / "mm.png").string(), mm);
  const DepthFrame assumed = ReadDepthFrame(dir.path() / "mm.png", nullptr);
  EXPECT_TRUE(assumed.scale_assumed);
  EXPECT_NEAR(assumed.median_depth_m, 0.45, 1e-6);
  EXPECT_EQ(assumed.depth_m.at<float>(0, 0), 0.f);
  EXPECT_NE(assumed.Describe().find("assumed"), std::string::npos);

  cv::Mat tenth(48, 64, CV_16U, cv::Scalar(6000));  // a table 0.6 m away in 0.1 mm units: 6 m as mm
  cv::imwrite((dir.path() / "tenth.png").string(), tenth);
  const std::string e = ErrorOf([&] { ReadDepthFrame(dir.path() / "tenth.png", nullptr); });
  EXPECT_NE(e.find("tenth.png"), std::string::npos) << e;
  EXPECT_NE(e.find("depth_scale_m_per_unit"), std::string::npos) << e;
  CameraFile cam;
  cam.intrinsics = {60, 60, 32, 24, 64, 48};
  cam.depth_scale_m_per_unit = 0.0001;
  const DepthFrame given = ReadDepthFrame(dir.path() / "tenth.png", &cam);
  EXPECT_FALSE(given.scale_assumed);
  EXPECT_NEAR(given.median_depth_m, 0.6, 1e-6);

  cam.intrinsics.width = 640;
  EXPECT_NE(ErrorOf([&] { ReadDepthFrame(dir.path() / "tenth.png", &cam); }).find("camera file says 640x48"),
            std::string::npos);

  WriteNpy(dir.path() / "m.npy", cv::Mat(48, 64, CV_32F, cv::Scalar(0.7f)));
  const DepthFrame npy = ReadDepthFrame(dir.path() / "m.npy", nullptr);
  EXPECT_NEAR(npy.median_depth_m, 0.7, 1e-6);
  EXPECT_EQ(npy.stored_as, "float32 npy");
  WriteNpy(dir.path() / "zero.npy", cv::Mat(4, 4, CV_32F, cv::Scalar(0.f)));
  EXPECT_NE(ErrorOf([&] { ReadDepthFrame(dir.path() / "zero.npy", nullptr); }).find("no valid depth"),
            std::string::npos);
}

TEST(DepthFrame, ReadsEveryRealFrameWithItsCameraFile) {
  REQUIRE_SHARED_DATA("rgbd_real");
  const std::filesystem::path root = test::SharedData() / "rgbd_real";
  struct Case {
    std::string camera, depth;
    double min_m, max_m;
  };
  const Case cases[] = {
      {"graspnet_baseline/intrinsics.json", "graspnet_baseline/depth.png", 0.35, 0.6},
      {"ucn_demo/intrinsics.json", "ucn_demo/000000-depth.png", 0.3, 1.5},
      {"gqcnn_primesense/intrinsics.json", "gqcnn_primesense/clutter/depth_0.npy", 0.5, 0.9},
      {"arc_parallel_jaw/intrinsics_camera-0.json", "arc_parallel_jaw/input-0.depth.png", 0.3, 1.5},
      {"arc_suction/intrinsics.json", "arc_suction/test-image.depth.png", 0.3, 1.5},
  };
  for (const Case& c : cases) {
    const CameraFile cam = LoadCameraFile(root / c.camera);
    const DepthFrame f = ReadDepthFrame(root / c.depth, &cam);
    EXPECT_FALSE(f.scale_assumed) << c.depth;
    EXPECT_GT(f.median_depth_m, c.min_m) << c.depth << ": " << f.Describe();
    EXPECT_LT(f.median_depth_m, c.max_m) << c.depth << ": " << f.Describe();
  }
  // The ARC frames are in 0.1 mm: read as millimetres they put the tote several metres away, and that is refused.
  EXPECT_NE(ErrorOf([&] { ReadDepthFrame(root / "arc_suction/test-image.depth.png", nullptr); }).find("outside"),
            std::string::npos);
}

TEST(Undistort, MovesAPixelAsThePlumbBobModelSays) {
  CameraFile cam;
  cam.intrinsics = {100, 100, 50, 50, 101, 101};
  EXPECT_FALSE(cam.HasDistortion());
  cv::Mat img(101, 101, CV_32F, cv::Scalar(0));
  img.at<float>(50, 90) = 1.f;  // recorded at x = 0.4 (normalised)
  EXPECT_EQ(cv::norm(Undistort(img, cam, true), img, cv::NORM_INF), 0.0);
  cam.distortion = std::array<double, 5>{0.25, 0, 0, 0, 0};
  // A point at normalised x0 is recorded at x0 (1 + 0.25 x0^2): x0 = 0.3786 gives 0.3922 ... solve for 0.4:
  // x0 = 0.38533 (1 + 0.25 * 0.38533^2 = 1.03712; 0.38533 * 1.03712 = 0.39963). Pixel 50 + 38.5 = 88.5.
  const cv::Mat u = Undistort(img, cam, true);
  cv::Point at;
  cv::minMaxLoc(u, nullptr, nullptr, nullptr, &at);
  EXPECT_EQ(at.y, 50);
  EXPECT_NEAR(at.x, 88.5, 1.0);
}

}  // namespace
}  // namespace grasp
