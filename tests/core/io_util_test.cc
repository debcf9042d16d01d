#include <grasp/core/io_util.h>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace grasp {
namespace {

TEST(IoUtil, WriteFileAtomicReplacesAndLeavesNoTemporary) {
  test::TempDir tmp;
  const auto p = tmp.path() / "sub" / "a.txt";
  WriteFileAtomic(p, "first");
  WriteFileAtomic(p, "second\n");
  EXPECT_EQ(ReadTextFile(p), "second\n");
  size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(p.parent_path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
}

TEST(IoUtil, ReadTextFileNamesAMissingFile) {
  test::TempDir tmp;
  try {
    ReadTextFile(tmp.path() / "nope.txt");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope.txt"), std::string::npos) << e.what();
  }
}

TEST(IoUtil, WarningSaysFileAndLine) {
  const Warning w{"a/b.txt", 7, "odd value"};
  const std::string s = w.ToString();
  EXPECT_NE(s.find("a/b.txt"), std::string::npos) << s;
  EXPECT_NE(s.find("7"), std::string::npos) << s;
  EXPECT_NE(s.find("odd value"), std::string::npos) << s;
}

}  // namespace
}  // namespace grasp
