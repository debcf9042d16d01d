# refine: depth geometry and optimisation-based grasp refinement (Ceres, NLopt), the refined-grasps file and
# refinement over a dataset. Torch-free, simulator-free.
grasp_library(refine
  SOURCES depth_geometry.cc height_map.cc refiner.cc antipodal_baseline.cc antipodal_check.cc refined_io.cc
          dataset_refine.cc tabletop.cc
  PUBLIC grasp::detect Ceres::ceres NLopt::nlopt)
