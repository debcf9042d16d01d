# refine: depth geometry and optimisation-based grasp refinement. Torch-free.
add_library(refine depth_geometry.cc)
target_include_directories(refine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(refine PUBLIC detect_core)
