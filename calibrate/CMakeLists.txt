# calibrate: hand-eye calibration (markers, recordings, solvers, observability, importers). Knows nothing of
# rectangles or networks; the arm's kinematics and grasp -> joints are in kinematics/.
grasp_library(calibrate
  SOURCES calibration_io.cc markers.cc markers_io.cc recording.cc recording_io.cc observability.cc rotations.cc
          hand_eye.cc closed_form_dof4.cc closed_form_kabsch.cc closed_form_dof6.cc bundle_adjustment.cc
          leave_one_out.cc opencv_hand_eye.cc importers.cc camera_importers.cc camera_importers_io.cc
          calibration_plan.cc calibration_plan_io.cc calibrate_recording.cc calibrate_recording_io.cc
          calibrate_request.cc
  PUBLIC grasp::core grasp::kinematics Eigen3::Eigen Ceres::ceres NLopt::nlopt opencv_calib3d opencv_aruco)
