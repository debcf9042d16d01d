// The fuzz targets: one table of every reader of outside data the command uses (issue 13), each harness feeding
// bytes to the public loader the command calls. A harness lets through only the reader's own input error
// (InputError; for the arm's serial decoder, the std::invalid_argument its header documents): any other exception,
// a crash, a hang, a sanitizer report or a broken invariant (abort) is a finding. The same functions run under
// libFuzzer (fuzz_main.cc, one executable per target, clang's GRASP_FUZZ build) and replay the saved findings in the
// normal build (tests/fuzz_regressions_test.cc).
//
// Readers with an in-memory entry point (...FromText, ...FromJson after ParseJsonText, ...FromBytes: the ones the
// file loaders read through) are fed directly; the others (images, OpenCV's FileStorage, libtorch archives, a
// recording whose corners are detected in its images) get the bytes as a file under /dev/shm, rewritten per input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace grasp::fuzz {

// How scripts/fuzz.sh turns the files a seed glob matches into seeds (fuzz_seeds, seeds.cc).
enum class SeedPrep {
  kCopy,          // the file as it is, when it is at most max_seed_bytes (bigger ones are left out)
  kHeadLines,     // text cut at a line end to at most max_seed_bytes
  kDepthCrop,     // an image or .npy read and cropped to small windows, written back in its own format and type
  kOpenCvCamera,  // a ROS camera_info YAML rewritten through cv::FileStorage as OpenCV YAML, XML and JSON
  kSmallModel,    // model files made by the toolkit's own writer with a tiny network (torch builds only)
};

struct FuzzTarget {
  const char* name;
  const char* reader;  // the loader(s) it drives, as the docs name them
  void (*run)(const uint8_t* data, size_t size);
  // Globs, each starting with the root it is under: "shared/" (GRASP_SHARED_DATA, ../shared/data), "data/" (the
  // source tree's data/), "gen/" (files scripts/fuzz.sh has the grasp command write).
  std::vector<const char*> seeds;
  SeedPrep prep = SeedPrep::kCopy;
  size_t max_seed_bytes = 64 * 1024;
  bool image = false;  // an image or model decoder (the 1 M bar) rather than a text reader (10 M)
};

// Every target of this build (the libtorch model readers only where GRASP_WITH_TORCH built them).
const std::vector<FuzzTarget>& Targets();
// The target `name`; nullptr when there is none.
const FuzzTarget* FindTarget(const std::string& name);

}  // namespace grasp::fuzz
