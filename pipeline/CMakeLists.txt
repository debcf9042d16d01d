# pipeline: the stages joined through typed values (predictions -> refined grasps -> arm targets) and the chains the
# commands share: detection on a calibrated frame (detect_frame), the main job (demo), real frames (inspection,
# detection at the model's pixel scale).
grasp_library(pipeline SOURCES plan.cc targets.cc targets_io.cc dataset_report.cc dataset_report_io.cc
                               frame_inspection.cc frame_inspection_io.cc scaled_detection.cc depth_ranking.cc detect_frame.cc demo.cc
                               detect_request.cc refine_request.cc
  PUBLIC grasp::refine grasp::calibrate grasp::detect grasp::sim)
