// The fuzzers' findings, replayed: every file under tests/fuzz_regressions/<target>/ (a minimised input that once
// crashed, hung, tripped a sanitizer or let a foreign exception out of a reader) is fed through the same harness
// (fuzz/harnesses.cc) in the normal build. The harness lets through only the reader's own input error, so each file
// must now either read or be refused with a clear InputError; anything else fails (or kills) the test. See
// docs/reliability.md#fuzzing.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "fuzz/harnesses.h"

namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::path(GRASP_SOURCE_DIR) / "tests" / "fuzz_regressions";

std::vector<fs::path> Sorted(const fs::path& dir, bool folders) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (folders ? e.is_directory() : e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The targets only a libtorch build has.
bool TorchOnly(const std::string& name) { return name == "model" || name == "train_config"; }

}  // namespace

TEST(FuzzRegressions, EveryFolderIsATarget) {
  for (const fs::path& d : Sorted(kDir, true)) {
    const std::string name = d.filename().string();
    if (TorchOnly(name) && !grasp::fuzz::FindTarget(name)) continue;
    EXPECT_NE(grasp::fuzz::FindTarget(name), nullptr) << d << " names no fuzz target of fuzz/harnesses.cc";
  }
}

TEST(FuzzRegressions, EveryFindingIsReadOrRefusedWithAnInputError) {
  int replayed = 0;
  for (const fs::path& d : Sorted(kDir, true)) {
    const grasp::fuzz::FuzzTarget* t = grasp::fuzz::FindTarget(d.filename().string());
    if (!t) continue;  // a libtorch target in a build without it
    for (const fs::path& f : Sorted(d, false)) {
      SCOPED_TRACE(f.string());
      const std::string b = Bytes(f);
      // Minimised (-minimize_crash=1) to a few KB; a model file is a zip archive whose structure alone takes more
      // (its tensor entries are dropped, the 64-byte aligned code entries stay): 40 KB there.
      EXPECT_LE(b.size(), (TorchOnly(d.filename().string()) ? 40u : 8u) * 1024)
          << "a regression input should be minimised";
      EXPECT_NO_THROW(t->run(reinterpret_cast<const uint8_t*>(b.data()), b.size()));
      ++replayed;
    }
  }
  std::printf("replayed %d fuzz finding(s)\n", replayed);
}

// The seeds' own kind of input reads cleanly through every harness: an empty input and one byte.
TEST(FuzzRegressions, EveryHarnessTakesTrivialInputs) {
  for (const grasp::fuzz::FuzzTarget& t : grasp::fuzz::Targets()) {
    SCOPED_TRACE(t.name);
    const uint8_t one = '{';
    EXPECT_NO_THROW(t.run(nullptr, 0));
    EXPECT_NO_THROW(t.run(&one, 1));
  }
}
