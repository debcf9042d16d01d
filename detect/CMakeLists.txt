# detect_core: torch-free (rectangles, IoU, metric, datasets, splits, scoring, synthetic scenes, overlays).
add_library(detect_core
  io_util.cc grasp_rect.cc polygon.cc metric.cc camera.cc image_io.cc dataset.cc split.cc predictions.cc eval.cc
  gripper.cc synth.cc overlay.cc depth_blob_detector.cc rgbd_encoding.cc nms.cc augment.cc plot.cc)
target_include_directories(detect_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(detect_core PUBLIC Eigen3::Eigen ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(detect_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# detect_net: the network part; the only target that includes libtorch headers.
if(GRASP_WITH_TORCH)
  add_subdirectory(net)
endif()
