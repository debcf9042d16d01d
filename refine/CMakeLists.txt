# refine: depth geometry and optimisation-based grasp refinement (Ceres, NLopt). Torch-free, simulator-free.
grasp_library(refine
  SOURCES depth_geometry.cc height_map.cc refiner.cc antipodal_baseline.cc antipodal_check.cc
  PUBLIC grasp::detect Ceres::ceres NLopt::nlopt)
