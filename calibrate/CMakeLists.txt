# calibrate: hand-eye calibration and the arm's kinematics. Knows nothing of rectangles or networks.
add_library(calibrate dobot_kinematics.cc calibration_io.cc markers.cc recording.cc observability.cc hand_eye.cc
  synth_recording.cc importers.cc calibration_plan.cc grasp_to_joints.cc)
target_include_directories(calibrate PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(calibrate PUBLIC detect_core Eigen3::Eigen Ceres::ceres NLopt::nlopt opencv_calib3d opencv_aruco)
