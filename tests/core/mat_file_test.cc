#include <grasp/core/mat_file.h>

#include <cstring>
#include <fstream>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp {
namespace {

void Put32(std::string* s, uint32_t v) { s->append(reinterpret_cast<const char*>(&v), 4); }
void Pad(std::string* s) { s->append((8 - s->size() % 8) % 8, '\0'); }

// An uncompressed level-5 file holding one double matrix `name` of rows x cols (column-major values).
std::string MatWithDoubles(const std::string& name, int rows, int cols, const std::vector<double>& v) {
  std::string body;
  Put32(&body, 6);  // miUINT32 flags
  Put32(&body, 8);
  Put32(&body, 6);  // mxDOUBLE
  Put32(&body, 0);
  Put32(&body, 5);  // miINT32 dims
  Put32(&body, 8);
  Put32(&body, rows);
  Put32(&body, cols);
  Put32(&body, 1);  // miINT8 name
  Put32(&body, static_cast<uint32_t>(name.size()));
  body += name;
  Pad(&body);
  Put32(&body, 9);  // miDOUBLE data
  Put32(&body, static_cast<uint32_t>(8 * v.size()));
  body.append(reinterpret_cast<const char*>(v.data()), 8 * v.size());
  Pad(&body);
  std::string file = "MATLAB 5.0 MAT-file, written by a test";
  file.resize(116, ' ');
  file.append(8, '\0');
  file += '\x00';
  file += '\x01';
  file += "IM";
  Put32(&file, 14);  // miMATRIX
  Put32(&file, static_cast<uint32_t>(body.size()));
  return file + body;
}

void Write(const std::filesystem::path& p, const std::string& s) { std::ofstream(p, std::ios::binary) << s; }

TEST(MatFile, ReadsAnUncompressedMatrixColumnMajor) {
  test::TempDir dir;
  Write(dir / "a.mat", MatWithDoubles("K", 2, 3, {1, 2, 3, 4, 5, 6}));
  const MatFile m = ReadMatFile(dir / "a.mat");
  const MatArray& k = m.Get("K");
  ASSERT_EQ(k.dims, (std::vector<int>{2, 3}));
  EXPECT_EQ(k.At(1, 0), 2);
  EXPECT_EQ(k.At(0, 2), 5);
  EXPECT_THROW(k.At(2, 0), std::out_of_range);
  EXPECT_THROW(m.Get("poses"), InputError);
}

TEST(MatFile, BadFilesNameTheFile) {
  test::TempDir dir;
  Write(dir / "text.mat", std::string(200, 'x'));
  EXPECT_THROW(ReadMatFile(dir / "text.mat"), InputError);
  std::string cut = MatWithDoubles("K", 2, 3, {1, 2, 3, 4, 5, 6});
  cut.resize(cut.size() - 20);
  Write(dir / "cut.mat", cut);
  try {
    ReadMatFile(dir / "cut.mat");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cut.mat"), std::string::npos) << e.what();
  }
  std::string bad_count = MatWithDoubles("K", 2, 4, {1, 2, 3, 4, 5, 6});  // says 8 elements, holds 6
  Write(dir / "count.mat", bad_count);
  EXPECT_THROW(ReadMatFile(dir / "count.mat"), InputError);
}

TEST(MatFile, ReadsGraspNetsCompressedMeta) {
  REQUIRE_SHARED_DATA("rgbd_real/graspnet_baseline/meta.mat");
  const MatFile m = ReadMatFile(test::SharedData() / "rgbd_real/graspnet_baseline/meta.mat");
  const MatArray& poses = m.Get("poses");
  ASSERT_EQ(poses.dims, (std::vector<int>{3, 4, 9}));
  const MatArray& K = m.Get("intrinsic_matrix");
  EXPECT_NEAR(K.At(0, 0), 631.54864502, 1e-6);  // as SOURCES.md and intrinsics.json give it
  EXPECT_NEAR(K.At(1, 2), 366.49904066, 1e-6);
  EXPECT_EQ(m.Get("factor_depth").values.at(0), 1000);
  EXPECT_EQ(m.Get("cls_indexes").values.size(), 9u);
  // Every pose is a rotation: its columns are orthonormal; every object is in front of the camera, 0.3-0.6 m away.
  for (int k = 0; k < 9; ++k) {
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        double dot = 0;
        for (int i = 0; i < 3; ++i) dot += poses.At(i, a, k) * poses.At(i, b, k);
        EXPECT_NEAR(dot, a == b ? 1 : 0, 1e-4);
      }
    EXPECT_GT(poses.At(2, 3, k), 0.3);
    EXPECT_LT(poses.At(2, 3, k), 0.6);
  }
}

}  // namespace
}  // namespace grasp
