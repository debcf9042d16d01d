// One libFuzzer executable per target: this file compiled with GRASP_FUZZ_TARGET set to the target's name
// (fuzz/CMakeLists.txt), the harness taken from the one table (harnesses.cc).
#include <cstdio>
#include <cstdlib>

#include "harnesses.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const grasp::fuzz::FuzzTarget* target = [] {
    const grasp::fuzz::FuzzTarget* t = grasp::fuzz::FindTarget(GRASP_FUZZ_TARGET);
    if (!t) {
      std::fprintf(stderr, "fuzz: no target %s in the table\n", GRASP_FUZZ_TARGET);
      std::abort();
    }
    return t;
  }();
  target->run(data, size);
  return 0;
}
