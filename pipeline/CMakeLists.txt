# pipeline: the stages joined through typed values (predictions -> refined grasps -> arm targets).
grasp_library(pipeline SOURCES pipeline.cc frame_inspection.cc scaled_detection.cc bench_real.cc PUBLIC grasp::refine grasp::calibrate grasp::detect)
