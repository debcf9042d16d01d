# calibrate: hand-eye calibration, the arm's kinematics, grasp -> joints. Knows nothing of rectangles or networks.
grasp_library(calibrate
  SOURCES dobot_kinematics.cc calibration_io.cc markers.cc recording.cc observability.cc hand_eye.cc
          synth_recording.cc importers.cc calibration_plan.cc grasp_to_joints.cc
  PUBLIC grasp::core Eigen3::Eigen Ceres::ceres NLopt::nlopt opencv_calib3d opencv_aruco)
