# pipeline: the stages joined through typed values (predictions -> refined grasps -> arm targets), the refinement
# benchmarks on the simulator, and real frames (inspection, detection at the model's pixel scale, bench real).
grasp_library(pipeline SOURCES plan.cc targets.cc bench_refine.cc dataset_report.cc frame_inspection.cc
                               scaled_detection.cc detect_frame.cc bench_real.cc demo.cc
  PUBLIC grasp::refine grasp::calibrate grasp::detect grasp::sim)
