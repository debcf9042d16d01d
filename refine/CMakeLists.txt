# refine: depth geometry and optimisation-based grasp refinement (Ceres, NLopt), the refined-grasps file and
# refinement over a dataset. Torch-free, simulator-free.
# refine_internal.h (what the refiner's sources share) is not installed.
file(GLOB refine_headers "${CMAKE_CURRENT_SOURCE_DIR}/*.h")
list(REMOVE_ITEM refine_headers "${CMAKE_CURRENT_SOURCE_DIR}/refine_internal.h")
grasp_library(refine
  SOURCES depth_geometry.cc height_map.cc refiner.cc refine_scene.cc refine_problem.cc refine_steps.cc grasp_set.cc antipodal_baseline.cc antipodal_check.cc
          dataset_refine.cc dataset_refine_io.cc tabletop.cc
  PUBLIC grasp::detect Ceres::ceres NLopt::nlopt
  HEADERS ${refine_headers})
