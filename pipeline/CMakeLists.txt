# pipeline: the stages joined through typed values (predictions -> refined grasps -> arm targets), and the
# refinement benchmarks on the simulator.
grasp_library(pipeline SOURCES plan.cc targets.cc bench_refine.cc dataset_report.cc
  PUBLIC grasp::refine grasp::calibrate grasp::detect grasp::sim)
