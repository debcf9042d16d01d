#include <grasp/core/image_io.h>

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp {
namespace {

TEST(DepthKind, StringsRoundTrip) {
  for (DepthKind k : {DepthKind::kZ, DepthKind::kRange, DepthKind::kUnknown})
    EXPECT_EQ(DepthKindFromString(ToString(k)), k);
  EXPECT_ANY_THROW(DepthKindFromString("disparity"));
}

TEST(Depth, TiffIsExactPngIsMillimetresAndBadValuesAreHoles) {
  test::TempDir tmp;
  cv::Mat d(4, 5, CV_32F, cv::Scalar(0.5f));
  d.at<float>(1, 2) = 0.12345f;
  d.at<float>(2, 3) = std::numeric_limits<float>::quiet_NaN();
  d.at<float>(3, 4) = -1.0f;
  WriteDepth(tmp.path() / "d.tiff", d);
  const cv::Mat t = ReadDepth(tmp.path() / "d.tiff");
  ASSERT_EQ(t.type(), CV_32F);
  EXPECT_EQ(t.at<float>(1, 2), 0.12345f);
  EXPECT_EQ(t.at<float>(2, 3), 0.0f);  // NaN -> hole
  EXPECT_EQ(t.at<float>(3, 4), 0.0f);  // negative -> hole
  WriteDepth(tmp.path() / "d.png", t);
  const cv::Mat p = ReadDepth(tmp.path() / "d.png");
  EXPECT_NEAR(p.at<float>(1, 2), 0.123f, 1e-6);  // whole millimetres
  EXPECT_NEAR(p.at<float>(0, 0), 0.5f, 1e-6);
  EXPECT_EQ(p.at<float>(2, 3), 0.0f);
}

TEST(Images, ColourRoundTripAndErrorsNameTheFile) {
  test::TempDir tmp;
  cv::Mat bgr(3, 4, CV_8UC3, cv::Scalar(10, 20, 30));
  WriteImageAtomic(tmp.path() / "c.png", bgr);
  const cv::Mat back = ReadColor(tmp.path() / "c.png");
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(back, bgr, cv::NORM_INF), 0);
  WriteFileAtomic(tmp.path() / "junk.png", "not an image");
  for (const char* name : {"junk.png", "missing.png"}) {
    try {
      ReadColor(tmp.path() / name);
      ADD_FAILURE() << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(ReadDepth(tmp.path() / "junk.png"), InputError);
}

}  // namespace
}  // namespace grasp
