cmake_minimum_required(VERSION 3.22)
project(grasp_toolkit VERSION 0.1.0 LANGUAGES CXX)

# Targets, bottom to top (a target uses only those below it; the README's table says which):
#   grasp::core        errors, atomic writes, JSON helpers, camera model, image/depth I/O, gripper, plane, maths
#   grasp::detect      rectangles, IoU, metric, datasets, splits, predictions, scoring, depth-blob baseline
#   grasp::detect_net  the REM network in libtorch (torch stays private to it)
#   grasp::sim         synthetic scenes, renderer, sensor model, the exact-geometry judge
#   grasp::refine      depth geometry, Ceres/NLopt refinement, the 3-D grasp
#   grasp::calibrate   hand-eye calibration, Dobot kinematics, grasp -> joints
#   grasp::pipeline    the stages joined: predictions -> refined grasps -> arm targets
#   grasp::arm         the Dobot's serial protocol, simulated arm, execution, calibration sessions
#   apps/grasp         the one command: options, library calls, printing

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# GRASP_FUZZ: the libFuzzer targets of fuzz/ (clang only), configured in its own folder (scripts/fuzz.sh: build-fuzz/).
# Everything is compiled with -fsanitize=fuzzer-no-link,address,undefined (coverage for libFuzzer, ASan and UBSan in
# the library code the harnesses reach), at -O1 (quicker to compile than -O2, as usual for fuzzing); only the fuzz
# executables link libFuzzer. Off, nothing of this touches the normal build.
option(GRASP_FUZZ "Build the libFuzzer targets of fuzz/ (clang; its own build folder)" OFF)
if(GRASP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GRASP_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Fuzz CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_CXX_FLAGS_FUZZ "-O1 -gline-tables-only" CACHE STRING "Flags of the fuzz build")
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  # Under ASan Eigen stops trusting malloc's alignment and offsets its blocks, while the Debian Ceres it links does
  # not: a matrix allocated on one side and freed on the other is freed 8 bytes off. ASan's malloc is 16-byte aligned
  # on x86-64, so both sides may use plain malloc (the same fix as scripts/test.sh --sanitize).
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  # The sloppiness lets ccache cache the objects compiled with a precompiled header (libtorch's, detect/net): it
  # hashes the .gch itself, and these two differences (defines and __TIME__ inside it) do not change the object.
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CMAKE_COMMAND} -E env CCACHE_SLOPPINESS=pch_defines,time_macros ${CCACHE_PROGRAM})
endif()

option(GRASP_WITH_TORCH "Build the libtorch network target (detect_net)" ON)
option(GRASP_BUILD_TESTS "Build the GoogleTest suites" ON)
# The Python module `grasp` (python/, docs/python.md): pybind11 from Debian's pybind11-dev, for /usr/bin/python3.
option(GRASP_PYTHON "Build the Python module (pybind11)" ON)
# OFF: only the tests whose code or binaries differ with GRASP_WITH_TORCH (the command's, the readers' edges, the
# fuzz regressions, the faults), not the nine library suites or the layout checks, which are the same sources with
# the same flags in either configuration. scripts/test.sh's build without the network uses it.
option(GRASP_LIBRARY_TESTS "With GRASP_BUILD_TESTS: also the library suites and the layout checks" ON)

# Tests find the real recorded data through the environment variable GRASP_SHARED_DATA at run time (default:
# ../shared/data beside the sources); nothing about it is compiled in, so changing it never rebuilds anything.

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d aruco)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)  # .mat files (core/mat_file)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
if(GRASP_WITH_TORCH)
  # Found here so its imported targets are visible to detect/net and tests alike.
  find_package(Torch REQUIRED)
endif()

add_compile_options(-Wall -Wextra)

include(GNUInstallDirs)
include(cmake/GraspLibrary.cmake)

add_subdirectory(core)
add_subdirectory(detect)
add_subdirectory(refine)
add_subdirectory(kinematics)
add_subdirectory(calibrate)
add_subdirectory(sim)
add_subdirectory(pipeline)
add_subdirectory(bench)
add_subdirectory(arm)
add_subdirectory(apps)
if(GRASP_FUZZ)
  add_subdirectory(fuzz)
endif()

include(cmake/GraspPackage.cmake)

if(GRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# After enable_testing(), so that its test is registered. Not in the fuzz build: a sanitized extension cannot be
# loaded into an unsanitized interpreter.
if(GRASP_PYTHON AND NOT GRASP_FUZZ)
  add_subdirectory(python)
endif()
