# detect: torch-free detection (rectangles, IoU, the rectangle metric, datasets, splits, predictions, scoring,
# overlays, the depth-blob baseline, the RGB-D encoding and augmentation the network is fed with).
grasp_library(detect
  SOURCES grasp_rect.cc polygon.cc metric.cc dataset.cc dataset_io.cc label_files.cc split.cc split_io.cc predictions.cc
          predictions_io.cc grasp_record_io.cc eval.cc eval_io.cc overlay.cc
          depth_blob_detector.cc rgbd_encoding.cc nms.cc augment.cc
  PUBLIC grasp::core)

# detect_net: the network part; the only target that includes libtorch headers.
if(GRASP_WITH_TORCH)
  add_subdirectory(net)
endif()
