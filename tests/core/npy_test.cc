#include <grasp/core/npy.h>

#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp {
namespace {

std::string Header(const std::string& dict) {
  std::string h = dict;
  while ((10 + h.size() + 1) % 64 != 0) h += ' ';
  h += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(h.size() & 0xff);
  out += static_cast<char>(h.size() >> 8);
  return out + h;
}

void Write(const std::filesystem::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

TEST(Npy, RoundTripFloat32AndFloat64) {
  test::TempDir dir;
  cv::Mat m(3, 4, CV_32F);
  for (int i = 0; i < 12; ++i) m.at<float>(i / 4, i % 4) = 0.25f * static_cast<float>(i) - 1.0f;
  WriteNpy(dir.path() / "a.npy", m);
  const cv::Mat back = ReadNpy(dir.path() / "a.npy");
  ASSERT_EQ(back.type(), CV_32F);
  ASSERT_EQ(back.rows, 3);
  ASSERT_EQ(back.cols, 4);
  EXPECT_EQ(cv::norm(back, m, cv::NORM_INF), 0.0);
  cv::Mat d;
  m.convertTo(d, CV_64F);
  WriteNpy(dir.path() / "b.npy", d);
  EXPECT_EQ(ReadNpy(dir.path() / "b.npy").type(), CV_64F);
}

TEST(Npy, ReadsHxWx1BigEndianAndUint16) {
  test::TempDir dir;
  // (2, 2, 1) big-endian float32: 1, 2, 3, 4.
  std::string data;
  for (float v : {1.f, 2.f, 3.f, 4.f}) {
    const unsigned char* b = reinterpret_cast<const unsigned char*>(&v);
    for (int i = 3; i >= 0; --i) data += static_cast<char>(b[i]);
  }
  Write(dir.path() / "be.npy", Header("{'descr': '>f4', 'fortran_order': False, 'shape': (2, 2, 1), }") + data);
  const cv::Mat m = ReadNpy(dir.path() / "be.npy");
  ASSERT_EQ(m.rows, 2);
  EXPECT_FLOAT_EQ(m.at<float>(1, 0), 3.f);
  const uint16_t u[2] = {1000, 65535};
  Write(dir.path() / "u.npy", Header("{'descr': '<u2', 'fortran_order': False, 'shape': (1, 2), }") +
                                  std::string(reinterpret_cast<const char*>(u), 4));
  const cv::Mat mu = ReadNpy(dir.path() / "u.npy");
  EXPECT_EQ(mu.type(), CV_16U);
  EXPECT_EQ(mu.at<uint16_t>(0, 1), 65535);
}

TEST(Npy, BadFilesNameTheFileAndTheProblem) {
  test::TempDir dir;
  const auto expect_error = [&](const std::string& name, const std::string& bytes, const std::string& what) {
    Write(dir.path() / name, bytes);
    try {
      ReadNpy(dir.path() / name);
      ADD_FAILURE() << name << " was read";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  expect_error("magic.npy", "PK\x03\x04 not numpy at all", "not an .npy file");
  expect_error("fortran.npy", Header("{'descr': '<f4', 'fortran_order': True, 'shape': (1, 1), }") + "abcd", "Fortran");
  expect_error("short.npy", Header("{'descr': '<f4', 'fortran_order': False, 'shape': (4, 4), }") + "abcd",
               "cut short");
  expect_error("dtype.npy", Header("{'descr': '<c16', 'fortran_order': False, 'shape': (1, 1), }") + std::string(16, 0),
               "unsupported dtype");
  expect_error("shape.npy",
               Header("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 3), }") + std::string(48, 0), "shape");
  expect_error("huge.npy", Header("{'descr': '<f4', 'fortran_order': False, 'shape': (99999999999, 2), }"),
               "too large");
  expect_error("header.npy", std::string("\x93NUMPY\x01\x00\xff\x00", 10) + "{'descr'", "cut short");
}

TEST(Npy, ReadsTheRealPrimesenseDepth) {
  REQUIRE_SHARED_DATA("rgbd_real/gqcnn_primesense");
  const cv::Mat d = ReadNpy(test::SharedData() / "rgbd_real/gqcnn_primesense/clutter/depth_0.npy");
  ASSERT_EQ(d.type(), CV_32F);
  EXPECT_EQ(d.cols, 640);
  EXPECT_EQ(d.rows, 480);
  // The board is about 0.7 m below the camera (SOURCES.md).
  EXPECT_GT(d.at<float>(240, 320), 0.5f);
  EXPECT_LT(d.at<float>(240, 320), 0.9f);
}

}  // namespace
}  // namespace grasp
