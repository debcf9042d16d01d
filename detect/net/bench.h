// The detector networks' latency at batch 1 on this machine's cores (what `grasp bench detect` reports): the full
// networks with and without the REM, the shipped model, interleaved paired ratios, and a width x size sweep. The
// measuring, which writes its report as JSON as it goes, is in bench_io.h.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace grasp::net {

struct BenchDetectOptions {
  int runs = 30;  // timed forward passes (at least 1)
  int warmup = 5;
  int size = 320;  // input pixels (square)
  int threads = 2;
  int rem_channels = 256;            // REM width of the full networks
  std::filesystem::path model;       // measured under "shipped" when the file exists
  std::vector<double> sweep_widths;  // also time the shipped network (untrained weights) at these widths...
  std::vector<int> sweep_sizes;      // ...and input sizes (multiples of 32; empty: `size`)
  void Check() const;                // throws InputError naming the field
};

}  // namespace grasp::net
