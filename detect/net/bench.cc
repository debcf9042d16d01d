#include <grasp/detect/net/bench.h>

#include <string>

#include <grasp/core/io_util.h>

namespace grasp::net {

void BenchDetectOptions::Check() const {
  if (runs < 1) throw InputError("bench detect: runs must be at least 1");
  if (warmup < 0) throw InputError("bench detect: warmup must be >= 0");
  if (size < 32) throw InputError("bench detect: size must be at least 32");
  if (threads < 1) throw InputError("bench detect: threads must be at least 1");
  for (int s : sweep_sizes)
    if (s % 32 != 0) throw InputError("sweep_sizes: " + std::to_string(s) + " is not a multiple of 32");
}

}  // namespace grasp::net
