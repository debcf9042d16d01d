# refine: depth geometry and optimisation-based grasp refinement (Ceres, NLopt). Torch-free.
add_library(refine depth_geometry.cc height_map.cc refiner.cc grasp_truth.cc antipodal_baseline.cc)
target_include_directories(refine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(refine PUBLIC detect_core Ceres::ceres NLopt::nlopt)
