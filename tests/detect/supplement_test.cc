// The Cornell supplement (RGB views of 626 more Cornell images): its annotation convention on hand-worked lines,
// its errors, its "no image" fill, and that it shares no image and no object with cornell/01.
#include <cmath>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <grasp/core/math.h>
#include <grasp/detect/dataset.h>
#include "tests/test_util.h"

namespace grasp {
namespace {

std::filesystem::path WriteFile(const std::filesystem::path& dir, const std::string& name, const std::string& text) {
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name) << text;
  return dir / name;
}

// θ = ((cls − 1) · 10° − 90°) mod 180°; centre the box's centre; w its x extent (edge 1 → 2), h its y extent.
TEST(SupplementLine, HandWorkedLines) {
  test::TempDir t;
  // Line 1 of the real pcd0201r_preprocessed_1.txt: cls 5 -> 40° - 90° = -50° -> 130°.
  const auto p = WriteFile(t.path(), "a.txt",
                           "5 127.238301 158.119972 155.633691 172.886488\n"
                           "1 10 20 30 25\n"   // cls 1: -90° -> 90°
                           "10 0 0 4 2\n"      // cls 10: 0°
                           "19 10 20 30 25\n"  // cls 19: 90°, the same orientation as cls 1
                           "\n"
                           "14 50.5 60 70.5 61\n");  // cls 14: 130° - 90° = 40°
  const RectFileResult r = ReadSupplementAnnotationFile(p);
  ASSERT_EQ(r.rects.size(), 5u);
  EXPECT_TRUE(r.warnings.empty());
  const GraspRect& a = r.rects[0].rect;
  EXPECT_NEAR(a.x, (127.238301 + 155.633691) / 2, 1e-9);
  EXPECT_NEAR(a.y, (158.119972 + 172.886488) / 2, 1e-9);
  EXPECT_NEAR(a.w, 155.633691 - 127.238301, 1e-9);
  EXPECT_NEAR(a.h, 172.886488 - 158.119972, 1e-9);
  EXPECT_NEAR(a.theta, 130 * kDeg, 1e-12);
  EXPECT_EQ(r.rects[0].line, 1);
  EXPECT_NEAR(r.rects[1].rect.theta, 90 * kDeg, 1e-12);
  EXPECT_NEAR(r.rects[2].rect.theta, 0, 1e-12);
  EXPECT_NEAR(r.rects[3].rect.theta, 90 * kDeg, 1e-12);
  EXPECT_NEAR(r.rects[4].rect.theta, 40 * kDeg, 1e-12);
  EXPECT_EQ(r.rects[4].line, 6);
  // cls 10 (0°): the closing edge c0 -> c1 runs along +x with length w = 4; the plate edge c1 -> c2 along y, h = 2.
  const Corners& c = r.rects[2].corners;
  EXPECT_NEAR((c[1] - c[0]).x(), 4, 1e-9);
  EXPECT_NEAR((c[1] - c[0]).y(), 0, 1e-9);
  EXPECT_NEAR((c[2] - c[1]).norm(), 2, 1e-9);
  // cls 14 (40°, counter-clockwise on screen, y down): edge 1 -> 2 goes right and up.
  const Corners& d = r.rects[4].corners;
  const Vec2 e = d[1] - d[0];
  EXPECT_NEAR(std::atan2(-e.y(), e.x()), 40 * kDeg, 1e-9);
}

TEST(SupplementLine, BadLinesNameFileAndLine) {
  test::TempDir t;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"0 1 2 3 4\n", "outside 1...19"}, {"20 1 2 3 4\n", "outside 1...19"}, {"2.5 1 2 3 4\n", "outside 1...19"},
      {"3 nan 2 3 4\n", "not finite"},   {"3 1 2 inf 4\n", "not finite"},    {"3 5 2 3 4\n", "inverted"},
      {"3 1 4 3 4\n", "inverted"},       {"3 1 2 3\n", "expected 5 values"}, {"3 1 2 3 4 5\n", "expected 5 values"},
      {"3 1 2 x 4\n", "not a number"}};
  int k = 0;
  for (const auto& [text, what] : cases) {
    const auto p = WriteFile(t.path(), "b" + std::to_string(k++) + ".txt", "7 1 1 5 5\n" + text);
    try {
      ReadSupplementAnnotationFile(p);
      ADD_FAILURE() << "no error for " << text;
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(p.string() + ":2:"), std::string::npos) << m;
      EXPECT_NE(m.find(what), std::string::npos) << m;
    }
  }
}

TEST(SupplementLine, EmptyFileIsAWarning) {
  test::TempDir t;
  const RectFileResult r = ReadSupplementAnnotationFile(WriteFile(t.path(), "e.txt", ""));
  EXPECT_TRUE(r.rects.empty());
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].message.find("empty"), std::string::npos);
}

TEST(NoImageMask, BorderConnectedBlackOnly) {
  cv::Mat img(40, 40, CV_8UC3, cv::Scalar(90, 120, 30));
  // A turned frame's fill: a black triangle in the top-left corner.
  std::vector<cv::Point> tri = {{0, 0}, {15, 0}, {0, 15}};
  cv::fillConvexPoly(img, tri, cv::Scalar(0, 0, 0));
  // Black inside the picture (an object's shadow) is picture, not fill.
  img(cv::Rect(20, 20, 6, 6)).setTo(cv::Scalar(0, 0, 0));
  // Near-black at the border is picture too: only exact black is fill.
  img(cv::Rect(39, 30, 1, 5)).setTo(cv::Scalar(0, 1, 0));
  const cv::Mat m = NoImageMask(img);
  EXPECT_EQ(m.at<uchar>(0, 0), 255);
  EXPECT_EQ(m.at<uchar>(3, 3), 255);
  EXPECT_EQ(m.at<uchar>(22, 22), 0);
  EXPECT_EQ(m.at<uchar>(32, 39), 0);
  EXPECT_EQ(m.at<uchar>(30, 30), 0);
  cv::Mat black;
  cv::inRange(img, cv::Scalar(0, 0, 0), cv::Scalar(0, 0, 0), black);
  EXPECT_EQ(cv::countNonZero(m), cv::countNonZero(black) - 36);
}

TEST(SupplementReal, LoadsEveryViewWithObjectsAndReportsTheEmptyFiles) {
  REQUIRE_SHARED_DATA("cornell_supplement");
  const Dataset ds = LoadDataset(test::SharedData() / "cornell_supplement");
  EXPECT_EQ(ds.format, "cornell_supplement");
  EXPECT_EQ(ds.samples.size(), 1250u);
  ASSERT_EQ(ds.incomplete.size(), 2u);
  std::set<std::string> empty;
  for (const Warning& w : ds.warnings)
    if (w.message.find("empty") != std::string::npos) empty.insert(std::filesystem::path(w.file).filename());
  EXPECT_EQ(empty, (std::set<std::string>{"pcd1003r_preprocessed_2.txt", "pcd1024r_preprocessed_2.txt"}));
  std::set<int> images, objects;
  for (const Sample& s : ds.samples) {
    EXPECT_TRUE(s.rgb_only);
    EXPECT_DOUBLE_EQ(s.pixel_scale, 0.70);
    EXPECT_GE(s.object_id, 0) << s.id;
    images.insert(s.image_number);
    objects.insert(s.object_id);
    for (const LabelledGrasp& g : s.positives) {
      EXPECT_GT(g.rect.w, 0);
      EXPECT_GE(g.rect.theta, 0);
      EXPECT_LT(g.rect.theta, kPi);
    }
  }
  EXPECT_EQ(images.size(), 626u);
  EXPECT_EQ(objects.size(), 210u);
  // Depth is "no measurement" everywhere, at the view's size.
  const cv::Mat d = LoadSampleDepth(ds.samples.front());
  EXPECT_EQ(d.size(), cv::Size(224, 224));
  EXPECT_EQ(cv::countNonZero(d), 0);
}

TEST(SupplementReal, SharesNoImageAndNoObjectWithCornell01) {
  REQUIRE_SHARED_DATA("cornell_supplement");
  REQUIRE_SHARED_DATA("cornell/01");
  const Dataset sup = LoadDataset(test::SharedData() / "cornell_supplement");
  const Dataset c01 = LoadDataset(test::SharedData() / "cornell/01");
  std::set<int> c01_images, c01_objects;
  for (const Sample& s : c01.samples) {
    c01_images.insert(std::stoi(s.id.substr(3)));
    ASSERT_GE(s.object_id, 0);
    c01_objects.insert(s.object_id);
  }
  EXPECT_EQ(c01_objects.size(), 21u);
  int checked = 0;
  for (const std::vector<Sample>* v : {&sup.samples, &sup.incomplete})
    for (const Sample& s : *v) {
      EXPECT_EQ(c01_images.count(s.image_number), 0u) << s.id;
      EXPECT_EQ(c01_objects.count(s.object_id), 0u) << s.id << " object " << s.object_id;
      ++checked;
    }
  EXPECT_EQ(checked, 1252);
}

// As on cornell/01 (CornellReal.FirstEdgeIsMostlyTheLongerOne): w is the rectangle's first edge, the closing
// direction, which is the longer edge in most of Cornell's rectangles; the box's x extent must be it. (Overlays
// to look at: grasp gt --dataset ../shared/data/cornell_supplement --out /tmp/g.json && grasp draw --dataset
// ../shared/data/cornell_supplement --predictions /tmp/g.json --ids pcd0201_v1 pcd0550_v2 --max-candidates 1
// --out-dir /tmp/ov: the red plate edges sit beside the object, the green closing edges cross it.)
TEST(SupplementReal, ClosingEdgeIsMostlyTheLongerOne) {
  REQUIRE_SHARED_DATA("cornell_supplement");
  const Dataset ds = LoadDataset(test::SharedData() / "cornell_supplement");
  int longer = 0, n = 0;
  for (const Sample& s : ds.samples)
    for (const LabelledGrasp& g : s.positives) longer += g.rect.w > g.rect.h, ++n;
  EXPECT_GT(static_cast<double>(longer) / n, 0.8) << longer << " of " << n;
}

// The fill outside the turned frame is found on real views: the 75 px replicated padding covers most crops, so a
// third of the views show some fill (up to ~2 % of the view, in a corner after a large shift), always exactly
// black and border-connected.
TEST(SupplementReal, NoImageFillOnRealViews) {
  REQUIRE_SHARED_DATA("cornell_supplement");
  const Dataset ds = LoadDataset(test::SharedData() / "cornell_supplement");
  int with_fill = 0;
  for (size_t i = 0; i < ds.samples.size(); i += 25) {
    const cv::Mat bgr = ReadColor(ds.samples[i].rgb_path);
    const cv::Mat m = NoImageMask(bgr);
    const double f = cv::countNonZero(m) / static_cast<double>(m.total());
    EXPECT_LT(f, 0.05) << ds.samples[i].id;
    with_fill += f > 0;
    cv::Mat black;
    cv::inRange(bgr, cv::Scalar(0, 0, 0), cv::Scalar(0, 0, 0), black);
    EXPECT_EQ(cv::countNonZero(m & ~black), 0);
  }
  EXPECT_GE(with_fill, 5);
}

}  // namespace
}  // namespace grasp
