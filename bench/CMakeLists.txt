# bench: the benchmarks behind `grasp bench refine`, `bench refine-dataset`, `bench real` and `bench calibrate`, each a
# library call returning a typed result and its JSON (the network's own benchmark, `bench detect`, is in detect/net:
# it needs libtorch).
grasp_library(bench SOURCES bench_refine.cc bench_refine_io.cc bench_real.cc bench_real_io.cc bench_calibrate.cc
                    bench_calibrate_io.cc bench_real_summary.cc bench_detection.cc bench_detection_io.cc
  PUBLIC grasp::pipeline grasp::calibrate grasp::refine grasp::sim)
