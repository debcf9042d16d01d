#include <grasp/core/json_io.h>

#include <gtest/gtest.h>

#include "tests/test_util.h"

namespace grasp {
namespace {

TEST(JsonIo, ReadJsonFileNamesTheFile) {
  test::TempDir tmp;
  WriteFileAtomic(tmp.path() / "ok.json", R"({"a": 1})");
  EXPECT_EQ(ReadJsonFile(tmp.path() / "ok.json").at("a"), 1);
  WriteFileAtomic(tmp.path() / "bad.json", R"({"a": )");
  for (const char* name : {"bad.json", "missing.json"}) {
    try {
      ReadJsonFile(tmp.path() / name);
      ADD_FAILURE() << name;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
}

TEST(JsonIo, JsonFieldsReadsKnownKeysAndNamesBadOnes) {
  const nlohmann::json j = {{"n", 3}, {"x", 0.5}, {"flag", true}, {"name", "a"}, {"sub", {{"k", 1}}}};
  const JsonFields f(j, "cfg", {"n", "x", "flag", "name", "sub", "absent"});
  int n = 0;
  double x = 0, absent = 42;
  bool flag = false;
  std::string name;
  f.Get("n", &n), f.Get("x", &x), f.Get("flag", &flag), f.Get("name", &name), f.Get("absent", &absent);
  EXPECT_EQ(n, 3);
  EXPECT_EQ(x, 0.5);
  EXPECT_TRUE(flag);
  EXPECT_EQ(name, "a");
  EXPECT_EQ(absent, 42);  // absent keys keep the default
  EXPECT_EQ(f.Sub("sub").at("k"), 1);
  EXPECT_TRUE(f.Sub("absent").empty());
  EXPECT_EQ(f.Where("sub").ToString(), "cfg: /sub");
  try {
    JsonFields(j, "cfg", {"n"});
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cfg"), std::string::npos) << e.what();
  }
  int wrong = 0;
  try {
    f.Get("x", &wrong);  // 0.5 is no integer
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "cfg: /x: must be an integer, got 0.5");
  }
  EXPECT_THROW(f.Get("name", &x), InputError);
  EXPECT_THROW(JsonFields(nlohmann::json::array(), "cfg", {}), InputError);
}

TEST(JsonIo, FormatTagReadsFormatThenTheOldSchemaKey) {
  EXPECT_EQ(FormatTag({{"format", "grasp-x/1"}}), "grasp-x/1");
  EXPECT_EQ(FormatTag({{"schema", "grasp-x/1"}}), "grasp-x/1");
  EXPECT_EQ(FormatTag({{"a", 1}}), "");
  EXPECT_NO_THROW(CheckFormatTag({{"schema", "grasp-x/1"}}, "grasp-x/1", "f"));
  EXPECT_NO_THROW(CheckFormatTag({{"a", 1}}, "grasp-x/1", "f", Untagged::kAccepted));
  EXPECT_THROW(CheckFormatTag({{"a", 1}}, "grasp-x/1", "f"), InputError);
  // Both keys: each must say the format (a camera file used to check both, every other reader only "format").
  EXPECT_NO_THROW(CheckFormatTag({{"format", "grasp-x/1"}, {"schema", "grasp-x/1"}}, "grasp-x/1", "f"));
  try {
    CheckFormatTag({{"format", "grasp-x/1"}, {"schema", "grasp-y/1"}}, "grasp-x/1", "both.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("both.json: /schema"), std::string::npos) << e.what();
  }
  try {
    CheckFormatTag({{"format", "grasp-y/1"}}, "grasp-x/1", "file.json", Untagged::kAccepted);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("file.json"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("grasp-y/1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace grasp
