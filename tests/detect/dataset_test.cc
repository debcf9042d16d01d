#include <grasp/detect/dataset.h>

#include <cmath>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <grasp/core/image_io.h>
#include <grasp/core/math.h>
#include "tests/test_util.h"

namespace grasp {
namespace {

namespace fs = std::filesystem;
using test::SharedData;
using test::TempDir;

void WriteText(const fs::path& p, const std::string& s) {
  std::ofstream f(p, std::ios::binary);
  f << s;
}

bool HasWarning(const std::vector<Warning>& ws, const std::string& file_part, int line) {
  for (const auto& w : ws)
    if (w.file.find(file_part) != std::string::npos && w.line == line) return true;
  return false;
}

TEST(CornellReal, EveryCompleteSampleLoads) {
  REQUIRE_SHARED_DATA("cornell/01");
  const Dataset ds = LoadCornell(SharedData() / "cornell/01");
  EXPECT_EQ(ds.samples.size(), 80u);
  EXPECT_TRUE(ds.incomplete.empty());
  EXPECT_EQ(ds.depth_kind, DepthKind::kRange);
  // Only the two files with NaN rows lose rectangles: 2 in pcd0132, 1 in pcd0165.
  EXPECT_EQ(ds.rects_skipped, 3);
  std::set<int> objects;
  for (const Sample& s : ds.samples) {
    EXPECT_FALSE(s.positives.empty()) << s.id;
    // pcd0154cneg.txt is an empty file in the real data; it is reported, not fatal.
    if (s.id != "pcd0154") {
      EXPECT_FALSE(s.negatives.empty()) << s.id;
    }
    EXPECT_GE(s.object_id, 26) << s.id;
    EXPECT_LE(s.object_id, 51) << s.id;
    objects.insert(s.object_id);
  }
  EXPECT_EQ(objects.size(), 21u);
  EXPECT_TRUE(HasWarning(ds.warnings, "pcd0154cneg.txt", 0));
  // Depth and colour decode at 640x480 for every sample.
  for (const Sample& s : ds.samples) {
    const cv::Mat d = LoadSampleDepth(s);
    const cv::Mat c = ReadColor(s.rgb_path);
    ASSERT_EQ(d.size(), cv::Size(640, 480)) << s.id;
    ASSERT_EQ(c.size(), cv::Size(640, 480)) << s.id;
    // Inpainted range image: no holes; the table runs from about 0.76 m (bottom) to 1.45 m (top).
    EXPECT_EQ(cv::countNonZero(d > 0), 640 * 480) << s.id;
    EXPECT_NEAR(d.at<float>(470, 320), 0.8, 0.15) << s.id;
    EXPECT_NEAR(d.at<float>(10, 320), 1.4, 0.2) << s.id;
  }
}

// A resized copy for scale studies: the same ids, objects and labels, the frames and every corner scaled alike.
TEST(CornellReal, AResizedCopyScalesFramesAndLabelsAlike) {
  REQUIRE_SHARED_DATA("cornell/01");
  TempDir t;
  Dataset ds = LoadCornell(SharedData() / "cornell/01");
  ds.samples.resize(3);
  EXPECT_EQ(WriteResizedDataset(ds, 0.5, t / "half"), 3);
  const Dataset half = LoadCornell(t / "half");
  ASSERT_EQ(half.samples.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const Sample &a = ds.samples[i], &b = half.samples[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.object_id, b.object_id);
    ASSERT_EQ(a.positives.size(), b.positives.size());
    ASSERT_EQ(a.negatives.size(), b.negatives.size());
    for (size_t k = 0; k < a.positives.size(); ++k) {
      EXPECT_NEAR(b.positives[k].rect.x, 0.5 * a.positives[k].rect.x, 1e-3);
      EXPECT_NEAR(b.positives[k].rect.w, 0.5 * a.positives[k].rect.w, 1e-3);
      EXPECT_NEAR(b.positives[k].rect.theta, a.positives[k].rect.theta, 1e-6);
    }
    const cv::Mat d = LoadSampleDepth(b), da = LoadSampleDepth(a);
    ASSERT_EQ(d.size(), cv::Size(320, 240));
    EXPECT_EQ(ReadColor(b.rgb_path).size(), cv::Size(320, 240));
    // Nearest neighbour: every depth of the copy is one of the original's.
    EXPECT_FLOAT_EQ(d.at<float>(120, 160), da.at<float>(240, 320));
  }
  EXPECT_THROW(WriteResizedDataset(ds, 20, t / "x"), InputError);
}

TEST(CornellReal, NaNRowsAreSkippedCountedAndNamed) {
  REQUIRE_SHARED_DATA("cornell/01");
  const fs::path dir = SharedData() / "cornell/01";
  const RectFileResult a = ReadCornellRectFile(dir / "pcd0132cpos.txt");
  EXPECT_EQ(a.rects.size(), 3u);
  EXPECT_EQ(a.skipped, 2);
  EXPECT_TRUE(HasWarning(a.warnings, "pcd0132cpos.txt", 9));
  EXPECT_TRUE(HasWarning(a.warnings, "pcd0132cpos.txt", 13));
  const RectFileResult b = ReadCornellRectFile(dir / "pcd0165cpos.txt");
  EXPECT_EQ(b.rects.size(), 2u);
  EXPECT_EQ(b.skipped, 1);
  EXPECT_TRUE(HasWarning(b.warnings, "pcd0165cpos.txt", 9));
  for (const auto& r : a.rects) EXPECT_TRUE(std::isfinite(r.rect.x) && std::isfinite(r.rect.theta));
}

TEST(CornellReal, FirstEdgeIsMostlyTheLongerOne) {
  // SOURCES.md: the first edge (closing direction, the opening w) is the longer edge in most rectangles.
  REQUIRE_SHARED_DATA("cornell/01");
  const Dataset ds = LoadCornell(SharedData() / "cornell/01");
  int longer = 0, total = 0;
  for (const Sample& s : ds.samples)
    for (const auto& g : s.positives) {
      ++total;
      longer += g.rect.w >= g.rect.h;
    }
  EXPECT_GT(total, 300);
  EXPECT_GT(static_cast<double>(longer) / total, 0.8);
}

TEST(CornellFiles, TruncatedGarbageAndEmptyLabelFiles) {
  TempDir t;
  WriteText(t / "trunc.txt", "1 1\n11 1\n11 6\n1 6\n5 5\n6 6\n");
  RectFileResult r = ReadCornellRectFile(t / "trunc.txt");
  EXPECT_EQ(r.rects.size(), 1u);
  EXPECT_EQ(r.skipped, 1);
  EXPECT_TRUE(HasWarning(r.warnings, "trunc.txt", 5));

  WriteText(t / "garbage.txt", "1 1\n11 abc\n11 6\n1 6\n0 0\n10 0\n10 5\n0 5\n");
  r = ReadCornellRectFile(t / "garbage.txt");
  EXPECT_EQ(r.rects.size(), 1u);
  EXPECT_EQ(r.skipped, 1);
  EXPECT_TRUE(HasWarning(r.warnings, "garbage.txt", 2));

  WriteText(t / "binary.txt", std::string("\x89PNG\r\n\x1a\n\0\0\0", 11));
  r = ReadCornellRectFile(t / "binary.txt");
  EXPECT_TRUE(r.rects.empty());
  EXPECT_EQ(r.skipped, 1);
  ASSERT_EQ(r.warnings.size(), 1u);

  WriteText(t / "empty.txt", "");
  r = ReadCornellRectFile(t / "empty.txt");
  EXPECT_TRUE(r.rects.empty());
  EXPECT_EQ(r.skipped, 0);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].message.find("empty"), std::string::npos);

  WriteText(t / "degenerate.txt", "1 1\n1 1\n1 1\n1 1\n");
  r = ReadCornellRectFile(t / "degenerate.txt");
  EXPECT_TRUE(r.rects.empty());
  EXPECT_EQ(r.skipped, 1);

  EXPECT_THROW(ReadCornellRectFile(t / "missing.txt"), InputError);
}

TEST(CornellFiles, TruncatedGarbageEmptyAndMissingDepth) {
  TempDir t;
  cv::Mat d(48, 64, CV_32F, cv::Scalar(0.8f));
  WriteDepth(t / "good.tiff", d);
  const std::string bytes = ReadTextFile(t / "good.tiff");
  WriteText(t / "trunc.tiff", bytes.substr(0, bytes.size() / 3));
  WriteText(t / "garbage.tiff", "this is not an image at all");
  WriteText(t / "empty.tiff", "");
  EXPECT_NO_THROW(ReadDepth(t / "good.tiff"));
  for (const char* name : {"trunc.tiff", "garbage.tiff", "empty.tiff", "missing.tiff"}) {
    try {
      ReadDepth(t / name);
      ADD_FAILURE() << name << " did not throw";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  // A colour image is not a depth image.
  cv::imwrite((t / "color.png").string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3)));
  EXPECT_THROW(ReadDepth(t / "color.png"), InputError);
}

TEST(CornellFiles, MissingDepthMarksSampleIncomplete) {
  TempDir t;
  cv::imwrite((t / "pcd0001r.png").string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(9, 9, 9)));
  WriteText(t / "pcd0001cpos.txt", "1 1\n11 1\n11 6\n1 6\n");
  cv::imwrite((t / "pcd0002r.png").string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(9, 9, 9)));
  WriteDepth(t / "pcd0002d.png", cv::Mat(48, 64, CV_32F, cv::Scalar(0.5f)));
  WriteText(t / "pcd0002cpos.txt", "1 1\n11 1\n11 6\n1 6\n");
  const Dataset ds = LoadCornell(t.path());
  ASSERT_EQ(ds.samples.size(), 1u);
  EXPECT_EQ(ds.samples[0].id, "pcd0002");
  ASSERT_EQ(ds.incomplete.size(), 1u);
  EXPECT_EQ(ds.incomplete[0].id, "pcd0001");
  bool named = false;
  for (const auto& w : ds.warnings) named |= w.message.find("pcd0001") != std::string::npos;
  EXPECT_TRUE(named);
  EXPECT_THROW(LoadCornell(t / "nope"), InputError);
}

TEST(DepthIo, SixteenBitPngIsMillimetres) {
  TempDir t;
  cv::Mat d(10, 12, CV_32F, cv::Scalar(0.5126f));
  d.at<float>(3, 4) = 0;              // a hole stays a hole
  d.at<float>(5, 6) = std::nanf("");  // NaN becomes a hole
  WriteDepth(t / "d.png", d);
  const cv::Mat raw = cv::imread((t / "d.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16U);
  EXPECT_EQ(raw.at<uint16_t>(0, 0), 513);  // 512.6 mm rounds to 513
  const cv::Mat back = ReadDepth(t / "d.png");
  EXPECT_NEAR(back.at<float>(0, 0), 0.513f, 1e-6);
  EXPECT_EQ(back.at<float>(3, 4), 0.f);
  EXPECT_EQ(back.at<float>(5, 6), 0.f);
  // Float TIFF keeps metres exactly; NaN read from a file becomes 0.
  cv::Mat f(10, 12, CV_32F, cv::Scalar(0.73125f));
  f.at<float>(1, 1) = std::nanf("");
  cv::imwrite((t / "d.tiff").string(), f);
  const cv::Mat bf = ReadDepth(t / "d.tiff");
  EXPECT_EQ(bf.at<float>(0, 0), 0.73125f);
  EXPECT_EQ(bf.at<float>(1, 1), 0.f);
}

TEST(CornellFiles, PointCloudProjectsToRange) {
  TempDir t;
  WriteText(t / "pcd0007.txt",
            "# .PCD v.7 - Point Cloud Data file format\nVERSION .7\nFIELDS x y z rgb index\nSIZE 4 4 4 4 4\n"
            "TYPE F F F F U\nCOUNT 1 1 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\nDATA ascii\n"
            "300 400 0 4.8e-39 0\n0 0 1000 4.8e-39 1283\nnan nan nan 0 5\n");
  const cv::Mat r = ReadCornellPointCloudAsRange(t / "pcd0007.txt");
  ASSERT_EQ(r.size(), cv::Size(640, 480));
  EXPECT_NEAR(r.at<float>(0, 0), 0.5f, 1e-6);  // |(300, 400, 0)| mm
  EXPECT_NEAR(r.at<float>(2, 3), 1.0f, 1e-6);  // index 1283 = row 2, column 3
  EXPECT_EQ(r.at<float>(0, 5), 0.f);           // NaN point: a hole
  EXPECT_EQ(cv::countNonZero(r), 2);
  // The parse alone (what the fuzz target drives on every input): the same two points, the hole left out.
  const std::vector<CloudPoint> pts = CornellPointCloudPointsFromText(ReadTextFile(t / "pcd0007.txt"), "pcd0007.txt");
  ASSERT_EQ(pts.size(), 2u);
  EXPECT_EQ(pts[1].index, 1283);
  EXPECT_FLOAT_EQ(pts[1].range_m, 1.0f);
  WriteText(t / "bad.txt", "VERSION .7\nDATA ascii\n1 2 three 4 5\n");
  try {
    ReadCornellPointCloudAsRange(t / "bad.txt");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.txt:3"), std::string::npos) << e.what();
  }
  // A sample with only a point cloud is complete and its depth comes from the cloud.
  cv::imwrite((t / "pcd0007r.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(1, 1, 1)));
  WriteText(t / "pcd0007cpos.txt", "1 1\n11 1\n11 6\n1 6\n");
  const Dataset ds = LoadCornell(t.path());
  ASSERT_EQ(ds.samples.size(), 1u);
  EXPECT_NEAR(LoadSampleDepth(ds.samples[0]).at<float>(2, 3), 1.0f, 1e-6);
}

TEST(ObjectIds, ConflictingImageObjectIsAnError) {
  TempDir t;
  WriteText(t / "z.txt", "0100 26 Mug pcdb_0001\n0100 26 Mug pcdb_0001\n0101 27 Cup pcdb_0001\nbroken\n");
  std::vector<Warning> w;
  const auto ids = ReadCornellObjectIds(t / "z.txt", &w);
  EXPECT_EQ(ids.at(100), 26);
  EXPECT_EQ(ids.at(101), 27);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_EQ(w[0].line, 4);
  WriteText(t / "z2.txt", "0100 26 Mug x\n0100 27 Mug x\n");
  EXPECT_THROW(ReadCornellObjectIds(t / "z2.txt", nullptr), InputError);
}

TEST(Jacquard, AngleSignAndFields) {
  TempDir t;
  fs::create_directories(t / "objA");
  cv::imwrite((t / "objA/0_objA_RGB.png").string(), cv::Mat(64, 64, CV_8UC3, cv::Scalar(5, 5, 5)));
  WriteDepth(t / "objA/0_objA_perfect_depth.tiff", cv::Mat(64, 64, CV_32F, cv::Scalar(1.5f)));
  WriteText(t / "objA/0_objA_grasps.txt", "30;20;30;40;10\n10;10;nan;5;5\n30;20;-90;40;10\n");
  const Dataset ds = LoadJacquard(t.path());
  ASSERT_EQ(ds.samples.size(), 1u);
  const Sample& s = ds.samples[0];
  ASSERT_EQ(s.positives.size(), 2u);
  EXPECT_EQ(ds.rects_skipped, 1);
  EXPECT_TRUE(HasWarning(ds.warnings, "0_objA_grasps.txt", 2));
  // Jacquard's +30 degrees turns clockwise on screen (towards +y): the closing line runs right-and-down (or, the
  // same line, left-and-up), at 30 degrees below the +x axis.
  const GraspRect& r = s.positives[0].rect;
  EXPECT_NEAR(r.theta, 150 * kPi / 180, 1e-12);
  const Vec2 d = s.positives[0].corners[1] - s.positives[0].corners[0];
  EXPECT_GT(d.x() * d.y(), 0);
  EXPECT_NEAR(d.y() / d.x(), std::tan(30 * kPi / 180), 1e-12);
  EXPECT_NEAR(d.norm(), 40, 1e-9);
  EXPECT_NEAR(s.positives[1].rect.theta, kPi / 2, 1e-12);
  EXPECT_EQ(ds.depth_kind, DepthKind::kZ);
}

TEST(JacquardReal, ViewsLoadWithDepth) {
  REQUIRE_SHARED_DATA("jacquard");
  const Dataset ds = LoadJacquard(SharedData() / "jacquard");
  // The recorded views come without grasp labels: all incomplete, but every depth decodes (LZW TIFF).
  EXPECT_TRUE(ds.samples.empty());
  ASSERT_EQ(ds.incomplete.size(), 10u);
  std::set<int> objects;
  for (const Sample& s : ds.incomplete) {
    objects.insert(s.object_id);
    const cv::Mat d = LoadSampleDepth(s);
    EXPECT_EQ(d.size(), cv::Size(1024, 1024));
    EXPECT_GT(cv::countNonZero(d > 0), 1024 * 1024 / 2) << s.id;
    const cv::Mat c = ReadColor(s.rgb_path);
    EXPECT_EQ(c.size(), cv::Size(1024, 1024));
  }
  EXPECT_EQ(objects.size(), 2u);
}

}  // namespace
}  // namespace grasp
