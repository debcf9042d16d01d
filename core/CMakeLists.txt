# core: what every module shares (errors and atomic writes, JSON helpers, camera model, image and depth I/O, the
# gripper, one plane, small maths). Eigen, OpenCV and nlohmann-json only.
grasp_library(core
  SOURCES io_util.cc json_io.cc camera.cc camera_io.cc camera_file.cc camera_file_io.cc depth_frame.cc frame_folder.cc
          mat_file.cc npy.cc image_io.cc gripper.cc gripper_io.cc plot.cc text.cc zip_reader.cc
  PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json
  PRIVATE ZLIB::ZLIB)
