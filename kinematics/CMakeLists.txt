# kinematics: the Dobot Magician's kinematics (forward, inverse, joint limits) and a camera-frame grasp planned into
# the arm's waypoints and joint targets (grasp_to_joints). Core only: calibrate, pipeline and arm build on it.
grasp_library(kinematics SOURCES dobot_kinematics.cc grasp_to_joints.cc PUBLIC grasp::core Eigen3::Eigen)
