cmake_minimum_required(VERSION 3.22)
project(grasp_toolkit VERSION 0.1.0 LANGUAGES CXX)

# Stack, bottom to top (dependencies point down only):
#   detect_core  (rectangles, IoU, metric, datasets, splits, synthetic scenes; Eigen + OpenCV)
#   detect_net   (REM network in libtorch; the only target that sees torch headers)
#   refine       (depth geometry, Ceres/NLopt refinement; needs detect_core)
#   calibrate    (hand-eye, Dobot kinematics; needs detect_core for camera model and image I/O)
#   apps/grasp   (the one command; glues everything)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(GRASP_WITH_TORCH "Build the libtorch network target (detect_net)" ON)
option(GRASP_BUILD_TESTS "Build the GoogleTest suites" ON)

# The one setting through which tests find the real recorded data beside the project.
set(GRASP_SHARED_DATA "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder with the real recorded data (Cornell, Jacquard, hand-eye); read-only")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d aruco)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
if(GRASP_WITH_TORCH)
  # Found here so its imported targets are visible to detect/net and tests alike.
  find_package(Torch REQUIRED)
endif()

add_compile_options(-Wall -Wextra)

add_subdirectory(detect)
add_subdirectory(refine)
add_subdirectory(calibrate)
add_subdirectory(arm)
add_subdirectory(apps)

if(GRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
