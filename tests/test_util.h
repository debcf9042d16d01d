// Test helpers: the shared data folder and temporary folders.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace grasp::test {

// ../shared/data (real recordings), from GRASP_SHARED_DATA at run time, else beside the sources. Read-only.
inline std::filesystem::path SharedData() {
  if (const char* env = std::getenv("GRASP_SHARED_DATA"); env && *env) return env;
  return std::filesystem::path(GRASP_SOURCE_DIR) / ".." / "shared" / "data";
}

// Skips the test (loudly) when the shared data is absent; CI always has it.
#define REQUIRE_SHARED_DATA(sub)                                                                     \
  do {                                                                                               \
    if (!std::filesystem::exists(::grasp::test::SharedData() / (sub))) {                             \
      if (std::getenv("CI")) FAIL() << "shared data missing in CI: " << ::grasp::test::SharedData(); \
      GTEST_SKIP() << "shared data not found at " << ::grasp::test::SharedData();                    \
    }                                                                                                \
  } while (0)

// A fresh temporary folder, removed when the object goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("grasp_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& s) const { return path_ / s; }

 private:
  std::filesystem::path path_;
};

}  // namespace grasp::test
