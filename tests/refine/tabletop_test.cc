#include <grasp/refine/tabletop.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>

namespace grasp::refine {
namespace {

// A table 0.5 m straight below a 600 px camera: 1200 px per metre at the table, so the default options read as
// a 288 px minimum footprint and a 10 px ring.
struct Table {
  Intrinsics K{600, 600, 320, 240, 640, 480};
  Plane plane{{0, 0, -1}, 0.5};
  cv::Mat height = cv::Mat::zeros(480, 640, CV_32F);
  cv::Mat valid = cv::Mat(480, 640, CV_8U, cv::Scalar(255));
  void Block(int x, int y, int w, int h, float value) { height(cv::Rect(x, y, w, h)).setTo(value); }
};

TEST(Tabletop, KeepsObjectsOnTheTableAndSaysWhyOthersWereDropped) {
  Table t;
  t.Block(300, 200, 60, 40, 0.03f);  // an object on the table
  t.Block(420, 300, 30, 30, 0.05f);  // another
  t.Block(620, 100, 20, 50, 0.05f);  // runs out of the frame on the right (a robot's base)
  t.Block(200, 400, 5, 5, 0.02f);    // a speck
  t.Block(40, 40, 120, 120, -0.1f);  // the floor beside the table ...
  t.Block(80, 80, 30, 30, 0.02f);    // ... with something on it, above the table's plane but not on the table
  t.Block(500, 150, 40, 40, 0.8f);   // taller than anything on a table
  // A sensor's shadow beside the first object: holes are neither table nor object.
  t.valid(cv::Rect(360, 200, 8, 40)).setTo(0);
  const TabletopSegmentation s = SegmentTabletop(t.height, t.valid, t.K, t.plane);
  EXPECT_NEAR(s.px_per_m, 1200, 1e-9);
  ASSERT_EQ(s.objects.size(), 2u);
  // Largest first; the corners the steep-side cut takes are not all given back.
  EXPECT_NEAR(s.objects[0].pixels, 60 * 40, 40);
  EXPECT_NEAR(s.objects[1].pixels, 30 * 30, 40);
  EXPECT_EQ(s.objects[0].box, cv::Rect(300, 200, 60, 40));
  EXPECT_NEAR(s.objects[0].centroid_px.x(), 329.5, 0.5);
  EXPECT_NEAR(s.objects[0].max_height_m, 0.03, 1e-6);
  EXPECT_EQ(s.dropped_border, 1);
  EXPECT_EQ(s.LabelAt(202, 402), 0);  // the speck: its sides are cut, nothing is left of it
  EXPECT_EQ(s.dropped_off_table, 1);
  EXPECT_EQ(s.dropped_tall, 1);
  EXPECT_EQ(s.LabelAt(330, 220), s.objects[0].label);
  EXPECT_EQ(s.LabelAt(435, 315), s.objects[1].label);
  EXPECT_EQ(s.LabelAt(630, 120), 0);
  EXPECT_EQ(s.LabelAt(95, 95), 0);
  EXPECT_EQ(s.LabelAt(-5, 10), 0);
  EXPECT_EQ(s.LabelAt(std::nan(""), 10), 0);
  EXPECT_NE(s.Summary().find("2 objects on the table"), std::string::npos) << s.Summary();
}

// A bar 80 x 20 px turned by 30 degrees in the image: the proposals close across it (its 20 px), at its centre,
// also turned by +-30 degrees, and one along it when its 80 px fit the gripper.
TEST(Tabletop, FootprintProposalsCloseAcrossTheFootprintsMinorAxis) {
  Table t;
  const double a = 30 * kPi / 180;  // the bar's long axis, image angle (y down)
  for (int y = 0; y < 480; ++y)
    for (int x = 0; x < 640; ++x) {
      const double dx = x - 320, dy = y - 240;
      const double along = dx * std::cos(a) + dy * std::sin(a), across = -dx * std::sin(a) + dy * std::cos(a);
      if (std::fabs(along) <= 40 && std::fabs(across) <= 10) t.height.at<float>(y, x) = 0.03f;
    }
  const TabletopSegmentation s = SegmentTabletop(t.height, t.valid, t.K, t.plane);
  ASSERT_EQ(s.objects.size(), 1u);
  const std::vector<GraspRect> wide = FootprintProposals(s, s.objects[0], 5, 200);
  ASSERT_EQ(wide.size(), 4u);
  EXPECT_NEAR(wide[0].x, 320, 1.0);
  EXPECT_NEAR(wide[0].y, 240, 1.0);
  // Closing across: the image angle a + 90 degrees, i.e. theta = -(a + 90 deg) (counter-clockwise, y up), mod pi.
  const double want = WrapAngle(-(a + kPi / 2));
  EXPECT_NEAR(std::fabs(AngleDiffModPi(wide[0].theta, want)), 0, 0.03) << wide[0].theta << " vs " << want;
  EXPECT_NEAR(wide[0].w, 21 + 2 * 5, 2.0);
  EXPECT_NEAR(std::fabs(AngleDiffModPi(wide[1].theta, wide[0].theta)), kPi / 6, 1e-9);
  EXPECT_NEAR(wide[3].w, 81 + 2 * 5, 2.0);  // along the bar
  EXPECT_NEAR(std::fabs(AngleDiffModPi(wide[3].theta, wide[0].theta)), kPi / 2, 0.03);
  // A gripper that cannot span the bar's length gets no proposal along it.
  EXPECT_EQ(FootprintProposals(s, s.objects[0], 5, 60).size(), 3u);
}

TEST(Tabletop, HolesAreNotObjects) {
  Table t;
  t.Block(300, 200, 60, 40, 0.03f);
  t.valid(cv::Rect(300, 200, 60, 40)).setTo(0);  // no depth where the height says "object"
  EXPECT_TRUE(SegmentTabletop(t.height, t.valid, t.K, t.plane).objects.empty());
}

TEST(Tabletop, APlaneSeenEdgeOnGivesNoObjects) {
  Table t;
  t.plane = Plane{{1, 0, 0}, 0.5};
  t.Block(300, 200, 60, 40, 0.03f);
  const TabletopSegmentation s = SegmentTabletop(t.height, t.valid, t.K, t.plane);
  EXPECT_TRUE(s.objects.empty());
  EXPECT_EQ(s.px_per_m, 0);
}

TEST(Tabletop, OptionsOutOfRangeNameTheOption) {
  Table t;
  TabletopOptions o;
  o.min_height_m = -1;
  try {
    SegmentTabletop(t.height, t.valid, t.K, t.plane, o);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("min_height_m"), std::string::npos);
  }
  o = {};
  o.max_height_m = o.min_height_m / 2;
  EXPECT_THROW(SegmentTabletop(t.height, t.valid, t.K, t.plane, o), InputError);
  o = {};
  o.min_ring_support = 1.5;
  EXPECT_THROW(SegmentTabletop(t.height, t.valid, t.K, t.plane, o), InputError);
}

}  // namespace
}  // namespace grasp::refine

namespace grasp::refine {
namespace {

TEST(Tabletop, ObjectsTouchingInTheImageAreCutApartWhereTheHeightJumps) {
  Table t;
  t.Block(300, 200, 60, 40, 0.03f);   // a box ...
  t.Block(360, 200, 40, 40, 0.08f);   // ... against a taller one
  t.Block(400, 200, 240, 40, 0.20f);  // ... against the robot's base, which runs out of the frame
  const TabletopSegmentation s = SegmentTabletop(t.height, t.valid, t.K, t.plane);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.dropped_border, 1);
  EXPECT_NE(s.LabelAt(330, 220), s.LabelAt(380, 220));
  EXPECT_GT(s.LabelAt(330, 220), 0);
  EXPECT_GT(s.LabelAt(380, 220), 0);
}

}  // namespace
}  // namespace grasp::refine
