#include <grasp/detect/rgbd_encoding.h>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>

namespace grasp {
namespace {

TEST(RgbdEncoding, ChannelsAndDepthNormalisation) {
  cv::Mat bgr(4, 4, CV_8UC3, cv::Scalar(10, 128, 255));  // B, G, R
  cv::Mat d(4, 4, CV_32F, cv::Scalar(0.5f));
  d.at<float>(0, 0) = 0.45f;  // 5 cm nearer than the median
  d.at<float>(0, 1) = 0.0f;   // a hole
  d.at<float>(0, 2) = 0.2f;   // far nearer: clipped
  d.at<float>(0, 3) = 0.6f;   // 10 cm further: 0.5 - 0.5 = 0
  const cv::Mat e = EncodeRgbd(bgr, d);
  const cv::Vec3f px = e.at<cv::Vec3f>(1, 1);
  EXPECT_FLOAT_EQ(px[0], 1.0f);           // R
  EXPECT_FLOAT_EQ(px[1], 128.f / 255.f);  // G
  EXPECT_FLOAT_EQ(px[2], 0.5f);           // the median depth
  EXPECT_NEAR(e.at<cv::Vec3f>(0, 0)[2], 0.75f, 1e-6);
  EXPECT_FLOAT_EQ(e.at<cv::Vec3f>(0, 1)[2], 0.5f);
  EXPECT_FLOAT_EQ(e.at<cv::Vec3f>(0, 2)[2], 1.0f);
  EXPECT_NEAR(e.at<cv::Vec3f>(0, 3)[2], 0.0f, 1e-6);
  EXPECT_THROW(EncodeRgbd(bgr, cv::Mat::zeros(4, 4, CV_32F)), InputError);
  EXPECT_THROW(EncodeRgbd(bgr, cv::Mat::zeros(3, 4, CV_32F)), InputError);
}

}  // namespace
}  // namespace grasp
