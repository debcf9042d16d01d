# libFuzzer targets of every reader of outside data (GRASP_FUZZ, clang only; scripts/fuzz.sh configures build-fuzz/).
# The targets are the entries of the one table in harnesses.cc: their names are read from it here, one executable
# fuzz_<name> each (fuzz_main.cc with GRASP_FUZZ_TARGET), the libtorch ones (after "#ifdef GRASP_FUZZ_WITH_TORCH" in
# the table) only with GRASP_WITH_TORCH. fuzz_seeds makes the seed corpora at run time. `grasp_fuzz_all` builds
# them all and nothing else (no command, no tests).
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/harnesses.cc" harness_source)
string(REGEX MATCH "targets = {.*\n  };" table "${harness_source}")
string(FIND "${table}" "#ifdef GRASP_FUZZ_WITH_TORCH" torch_at)
if(torch_at EQUAL -1)
  set(plain_table "${table}")
  set(torch_table "")
else()
  string(SUBSTRING "${table}" 0 ${torch_at} plain_table)
  string(SUBSTRING "${table}" ${torch_at} -1 torch_table)
endif()
string(REGEX MATCHALL "\n      {\"[a-z0-9_]+\"" plain_entries "${plain_table}")
string(REGEX MATCHALL "\n      {\"[a-z0-9_]+\"" torch_entries "${torch_table}")
if(NOT plain_entries)
  message(FATAL_ERROR "fuzz/CMakeLists.txt: no target found in the table of harnesses.cc")
endif()

# Only the library code the harnesses reach is compiled, from the libraries' own sources: the object files the
# linker took from the whole libraries (read from a link map), about half of them; not the solvers, the refiner, the
# simulator, the arm's link or the network, whose compiling was most of a cold fuzz build. A harness that needs more
# fails to link naming the symbol: add the file that defines it here.
set(fuzz_sources
  core/camera.cc core/camera_io.cc core/camera_file.cc core/camera_file_io.cc core/depth_frame.cc core/gripper.cc
  core/gripper_io.cc core/image_io.cc core/io_util.cc core/json_io.cc core/mat_file.cc core/npy.cc core/text.cc
  detect/dataset.cc detect/dataset_io.cc detect/label_files.cc detect/grasp_record_io.cc detect/eval.cc detect/eval_io.cc
  detect/grasp_rect.cc detect/metric.cc detect/polygon.cc detect/predictions.cc detect/predictions_io.cc detect/split.cc
  detect/split_io.cc
  calibrate/calibration_io.cc kinematics/dobot_kinematics.cc kinematics/grasp_to_joints.cc calibrate/importers.cc
  calibrate/camera_importers.cc calibrate/camera_importers_io.cc calibrate/markers.cc calibrate/markers_io.cc
  calibrate/recording.cc calibrate/recording_io.cc calibrate/rotations.cc
  pipeline/plan.cc pipeline/targets.cc pipeline/targets_io.cc
  arm/dobot_protocol.cc)
list(TRANSFORM fuzz_sources PREPEND "${PROJECT_SOURCE_DIR}/")
add_library(grasp_fuzz_code STATIC ${fuzz_sources})
target_include_directories(grasp_fuzz_code PUBLIC ${GRASP_BUILD_INCLUDE_DIR})
target_link_libraries(grasp_fuzz_code PUBLIC Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_calib3d
                      opencv_aruco nlohmann_json::nlohmann_json Ceres::ceres NLopt::nlopt ZLIB::ZLIB Threads::Threads)

# The table compiled twice: without the libtorch targets for the other executables (which then neither link nor load
# libtorch: it costs every start half a second), with them for the torch ones and fuzz_seeds.
set(fuzz_libs grasp_fuzz_code)
set(fuzz_calibration GRASP_FUZZ_CALIBRATION="${PROJECT_SOURCE_DIR}/data/calibration/dobot_eye_to_hand.json")
add_library(grasp_fuzz_harnesses STATIC harnesses.cc)
target_link_libraries(grasp_fuzz_harnesses PUBLIC ${fuzz_libs})
target_compile_definitions(grasp_fuzz_harnesses PRIVATE ${fuzz_calibration})
set(harnesses_of_seeds grasp_fuzz_harnesses)
if(GRASP_WITH_TORCH)
  add_library(grasp_fuzz_harnesses_torch STATIC harnesses.cc)
  target_link_libraries(grasp_fuzz_harnesses_torch PUBLIC grasp::detect_net ${fuzz_libs})
  target_compile_definitions(grasp_fuzz_harnesses_torch PRIVATE ${fuzz_calibration} GRASP_FUZZ_WITH_TORCH)
  set(harnesses_of_seeds grasp_fuzz_harnesses_torch)
endif()

set(fuzz_link -fsanitize=fuzzer,address,undefined)
add_custom_target(grasp_fuzz_all)
set(names "")
foreach(entry IN LISTS plain_entries torch_entries)
  string(REGEX REPLACE "\n      {\"([a-z0-9_]+)\"" "\\1" name "${entry}")
  list(FIND torch_entries "${entry}" is_torch)
  if(NOT is_torch EQUAL -1 AND NOT GRASP_WITH_TORCH)
    continue()
  endif()
  add_executable(fuzz_${name} fuzz_main.cc)
  target_compile_definitions(fuzz_${name} PRIVATE GRASP_FUZZ_TARGET="${name}")
  if(is_torch EQUAL -1)
    target_link_libraries(fuzz_${name} PRIVATE grasp_fuzz_harnesses)
  else()
    target_link_libraries(fuzz_${name} PRIVATE grasp_fuzz_harnesses_torch)
  endif()
  target_link_options(fuzz_${name} PRIVATE ${fuzz_link})
  add_dependencies(grasp_fuzz_all fuzz_${name})
  list(APPEND names ${name})
endforeach()
message(STATUS "fuzz targets: ${names}")

add_executable(fuzz_seeds seeds.cc)
target_link_libraries(fuzz_seeds PRIVATE ${harnesses_of_seeds})
target_link_options(fuzz_seeds PRIVATE -fsanitize=address,undefined)
if(GRASP_WITH_TORCH)
  # The tiny model seeds are written through the internal model_file.h, which includes libtorch.
  target_link_libraries(fuzz_seeds PRIVATE ${TORCH_LIBRARIES})
  target_compile_definitions(fuzz_seeds PRIVATE GRASP_FUZZ_WITH_TORCH)
  target_compile_options(fuzz_seeds PRIVATE -Wno-unused-parameter)
endif()
add_dependencies(grasp_fuzz_all fuzz_seeds)
