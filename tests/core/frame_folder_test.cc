#include <grasp/core/frame_folder.h>

#include <fstream>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp {
namespace {

void WriteIntrinsics(const std::filesystem::path& p, int w, int h, const char* extra = "") {
  std::ofstream(p) << "{\"fx\": 50, \"fy\": 50, \"cx\": " << w / 2 << ", \"cy\": " << h / 2 << ", \"width\": " << w
                   << ", \"height\": " << h << extra << "}";
}

TEST(FrameFolder, FindsFramesOfEachLayoutWithTheirCameraFiles) {
  test::TempDir dir;
  const auto root = dir.path();
  std::filesystem::create_directories(root / "sub");
  WriteIntrinsics(root / "intrinsics.json", 8, 6);
  cv::Mat d(6, 8, CV_16U, cv::Scalar(500)), c(6, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  cv::imwrite((root / "000001-depth.png").string(), d);
  cv::imwrite((root / "000001-color.png").string(), c);
  cv::imwrite((root / "sub" / "depth_3.png").string(), d);
  cv::imwrite((root / "sub" / "segmask_3.png").string(), cv::Mat(6, 8, CV_8U, cv::Scalar(1)));
  cv::imwrite((root / "test-heightmap.depth.png").string(), d);  // skipped: not a camera frame
  const std::vector<FramePaths> f = FindFrames(root);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].id, "000001-depth");
  EXPECT_EQ(f[0].color.filename(), "000001-color.png");
  EXPECT_TRUE(f[0].mask.empty());
  EXPECT_EQ(f[1].id, "sub/depth_3");
  EXPECT_EQ(f[1].camera, root / "intrinsics.json");  // found in the folder above
  EXPECT_EQ(f[1].mask.filename(), "segmask_3.png");
  const Frame fr = LoadFrame(f[1]);
  EXPECT_NEAR(fr.depth.median_depth_m, 0.5, 1e-6);
  EXPECT_EQ(fr.mask.at<uint8_t>(0, 0), 1);
}

TEST(FrameFolder, TwoCamerasInOneFolderAndClearErrors) {
  test::TempDir dir;
  const auto root = dir.path();
  WriteIntrinsics(root / "intrinsics_camera-0.json", 8, 6);
  WriteIntrinsics(root / "intrinsics_camera-1.json", 4, 3);
  cv::imwrite((root / "input-0.depth.png").string(), cv::Mat(6, 8, CV_16U, cv::Scalar(700)));
  cv::imwrite((root / "input-1.depth.png").string(), cv::Mat(3, 4, CV_16U, cv::Scalar(700)));
  const std::vector<FramePaths> f = FindFrames(root);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_EQ(f[0].camera.filename(), "intrinsics_camera-0.json");
  EXPECT_EQ(f[1].camera.filename(), "intrinsics_camera-1.json");
  EXPECT_EQ(LoadFrame(f[1]).depth.depth_m.cols, 4);
  // A colour image of the wrong size names itself and the camera file.
  cv::imwrite((root / "input-1.color.png").string(), cv::Mat(6, 8, CV_8UC3, cv::Scalar(0)));
  try {
    LoadFrame(FindFrames(root)[1]);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("input-1.color.png: 8x6"), std::string::npos) << e.what();
  }
  test::TempDir bare;
  cv::imwrite((bare.path() / "depth.png").string(), cv::Mat(6, 8, CV_16U, cv::Scalar(700)));
  EXPECT_THROW(FindFrames(bare.path()), InputError);  // no camera file anywhere
  test::TempDir empty;
  EXPECT_THROW(FindFrames(empty.path()), InputError);
}

TEST(FrameFolder, ReadsAllFiveRealFoldersWithTheirUnits) {
  REQUIRE_SHARED_DATA("rgbd_real");
  const std::map<std::string, int> expected = {
      {"graspnet_baseline", 1}, {"ucn_demo", 9}, {"gqcnn_primesense", 8}, {"arc_parallel_jaw", 4}, {"arc_suction", 2}};
  for (const auto& [folder, count] : expected) {
    const std::vector<FramePaths> frames = FindFrames(test::SharedData() / "rgbd_real" / folder);
    EXPECT_EQ(static_cast<int>(frames.size()), count) << folder;
    for (const FramePaths& p : frames) {
      const Frame f = LoadFrame(p);
      EXPECT_FALSE(f.depth.scale_assumed) << p.depth;
      EXPECT_FALSE(f.bgr.empty()) << p.depth;
      EXPECT_GT(f.depth.median_depth_m, 0.3) << p.depth;
      EXPECT_LT(f.depth.median_depth_m, 1.5) << p.depth;
      if (folder == "gqcnn_primesense") {
        EXPECT_FALSE(f.mask.empty()) << p.depth;
      }
    }
  }
}

}  // namespace
}  // namespace grasp
