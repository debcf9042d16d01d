include(GoogleTest)

# Tests find the real recorded data through the environment variable GRASP_SHARED_DATA at run time (set by .ci/run
# and scripts/test.sh; ../shared/data beside the sources is the fallback). Nothing of it is compiled in.
# grasp_test(name source... [LIBS lib...]): one GoogleTest executable, its tests registered with CTest.
function(grasp_test name)
  cmake_parse_arguments(T "" "" "LIBS" ${ARGN})
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE grasp::sim ${T_LIBS} GTest::gtest GTest::gtest_main)
  # Only the source folder is compiled in (the data path is read at run time), so a different GRASP_SHARED_DATA
  # never recompiles the tests.
  target_compile_definitions(${name} PRIVATE GRASP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# core: camera files and real depth frames
grasp_test(npy_test core/npy_test.cc)
grasp_test(camera_file_test core/camera_file_test.cc)
grasp_test(frame_folder_test core/frame_folder_test.cc)
grasp_test(mat_file_test core/mat_file_test.cc)

grasp_test(grasp_rect_test grasp_rect_test.cc)
grasp_test(polygon_test polygon_test.cc)
grasp_test(metric_test metric_test.cc)
grasp_test(dataset_test dataset_test.cc)
grasp_test(supplement_test supplement_test.cc)
grasp_test(split_test split_test.cc)
grasp_test(eval_test eval_test.cc)
grasp_test(predictions_test predictions_test.cc)
grasp_test(synth_test synth_test.cc)
grasp_test(depth_blob_detector_test depth_blob_detector_test.cc)
grasp_test(rgbd_encoding_test rgbd_encoding_test.cc)
grasp_test(nms_test nms_test.cc)
grasp_test(augment_test augment_test.cc)
grasp_test(gripper_test gripper_test.cc)
grasp_test(overlay_test overlay_test.cc)
grasp_test(camera_test core/camera_test.cc)
grasp_test(image_io_test core/image_io_test.cc)
grasp_test(io_util_test core/io_util_test.cc)
grasp_test(json_io_test core/json_io_test.cc)
grasp_test(plot_test core/plot_test.cc)
grasp_test(math_test core/math_test.cc)
grasp_test(plane_test core/plane_test.cc)

grasp_test(depth_geometry_test refine/depth_geometry_test.cc LIBS grasp::refine)
grasp_test(refiner_test refine/refiner_test.cc LIBS grasp::refine)
grasp_test(height_map_test refine/height_map_test.cc LIBS grasp::refine)
grasp_test(antipodal_baseline_test refine/antipodal_baseline_test.cc LIBS grasp::refine)
grasp_test(refined_io_test refine/refined_io_test.cc LIBS grasp::refine)
grasp_test(tabletop_test refine/tabletop_test.cc LIBS grasp::refine)
grasp_test(grasp_truth_test sim/grasp_truth_test.cc)
grasp_test(plan_test pipeline/plan_test.cc LIBS grasp::pipeline)
grasp_test(dataset_report_test pipeline/dataset_report_test.cc LIBS grasp::pipeline)
grasp_test(scaled_detection_test pipeline/scaled_detection_test.cc LIBS grasp::pipeline)
grasp_test(dobot_kinematics_test calibrate/dobot_kinematics_test.cc LIBS grasp::calibrate)
grasp_test(grasp_to_joints_test calibrate/grasp_to_joints_test.cc LIBS grasp::calibrate)
grasp_test(plan_end_to_end_test calibrate/plan_end_to_end_test.cc LIBS grasp::refine grasp::calibrate)
grasp_test(calibration_io_test calibrate/calibration_io_test.cc LIBS grasp::calibrate)
grasp_test(hand_eye_test calibrate/hand_eye_test.cc LIBS grasp::calibrate)
grasp_test(observability_test calibrate/observability_test.cc LIBS grasp::calibrate)
grasp_test(synth_recording_test calibrate/synth_recording_test.cc LIBS grasp::calibrate)
grasp_test(importers_test calibrate/importers_test.cc LIBS grasp::calibrate)
grasp_test(markers_test calibrate/markers_test.cc LIBS grasp::calibrate)
grasp_test(recording_test calibrate/recording_test.cc LIBS grasp::calibrate)
grasp_test(calibration_plan_test calibrate/calibration_plan_test.cc LIBS grasp::calibrate)
grasp_test(hand_eye_problem_test calibrate/hand_eye_problem_test.cc LIBS grasp::calibrate)
grasp_test(rotations_test calibrate/rotations_test.cc LIBS grasp::calibrate)
grasp_test(hand_eye_costs_test calibrate/hand_eye_costs_test.cc LIBS grasp::calibrate)
grasp_test(closed_form_dof4_test calibrate/closed_form_dof4_test.cc LIBS grasp::calibrate)
grasp_test(closed_form_kabsch_test calibrate/closed_form_kabsch_test.cc LIBS grasp::calibrate)
grasp_test(closed_form_dof6_test calibrate/closed_form_dof6_test.cc LIBS grasp::calibrate)
grasp_test(bundle_adjustment_test calibrate/bundle_adjustment_test.cc LIBS grasp::calibrate)
grasp_test(leave_one_out_test calibrate/leave_one_out_test.cc LIBS grasp::calibrate)
grasp_test(opencv_hand_eye_test calibrate/opencv_hand_eye_test.cc LIBS grasp::calibrate)
grasp_test(calibrate_recording_test calibrate/calibrate_recording_test.cc LIBS grasp::calibrate)
grasp_test(bench_calibrate_test calibrate/bench_calibrate_test.cc LIBS grasp::calibrate)

if(GRASP_WITH_TORCH)
  # These include detect_net's internal (torch) headers, so they link torch themselves.
  grasp_test(darknet_test net/darknet_test.cc LIBS grasp::detect_net ${TORCH_LIBRARIES})
  grasp_test(rotation_conv_test net/rotation_conv_test.cc LIBS grasp::detect_net ${TORCH_LIBRARIES})
  grasp_test(grasp_net_test net/grasp_net_test.cc LIBS grasp::detect_net ${TORCH_LIBRARIES})
  grasp_test(trainer_test net/trainer_test.cc LIBS grasp::detect_net ${TORCH_LIBRARIES})
  grasp_test(config_test net/config_test.cc LIBS grasp::detect_net ${TORCH_LIBRARIES})
  grasp_test(study_test net/study_test.cc LIBS grasp::detect_net)  # the installed headers alone: no torch needed
  grasp_test(bench_test net/bench_test.cc LIBS grasp::detect_net)
endif()

# Values at every edge of every reader (issue 13): wrong types, missing keys, 1e999, NaN, negative, zero, 1e10.
grasp_test(edge_values_test edge_values_test.cc LIBS grasp::pipeline grasp::calibrate grasp::refine)
if(GRASP_WITH_TORCH)
  target_link_libraries(edge_values_test PRIVATE grasp::detect_net)  # the training config and model readers
  target_compile_definitions(edge_values_test PRIVATE GRASP_EDGE_WITH_NET)
endif()

# End-to-end tests of the grasp command, including agreement with the independent scorer in ../shared/tools.
add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:grasp> ${PROJECT_SOURCE_DIR})
if(GRASP_WITH_TORCH)
  add_test(NAME cli_detector COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_detector_test.sh $<TARGET_FILE:grasp> ${PROJECT_SOURCE_DIR})
endif()

grasp_test(dobot_protocol_test arm/dobot_protocol_test.cc LIBS grasp::arm)
grasp_test(sim_arm_test arm/sim_arm_test.cc LIBS grasp::arm)
grasp_test(execute_test arm/execute_test.cc LIBS grasp::arm)
grasp_test(cli_options_test cli_options_test.cc LIBS grasp_app)
add_test(NAME cli_values COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_values_test.sh $<TARGET_FILE:grasp> ${PROJECT_SOURCE_DIR})
add_test(NAME cli_arm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_arm_test.sh $<TARGET_FILE:grasp>)
add_test(NAME cli_session COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_session_test.sh $<TARGET_FILE:grasp>)
# Faults (docs/reliability.md): every kind of output under SIGKILL, a full disk, a read-only or missing folder, two
# runs writing one folder. Root (as in CI) adds a tmpfs, a read-only remount and an unprivileged user; without root
# the injected write failure (RLIMIT_FSIZE) and the rest still run.
# The full-disk and read-only tests share one run (and its inputs). COST: started first under ctest -j, beside the
# short tests, rather than last.
foreach(mode kill disk+readonly concurrent)
  string(REPLACE "+" "_" name "faults_${mode}")
  add_test(NAME ${name}
           COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/faults_test.py $<TARGET_FILE:grasp> ${PROJECT_SOURCE_DIR} ${mode})
  set_tests_properties(${name} PROPERTIES LABELS faults TIMEOUT 900 COST 100)
endforeach()
add_test(NAME layering COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})

# The fuzzers' findings replayed through the same harnesses (fuzz/harnesses.cc) in the normal build:
# tests/fuzz_regressions/<target>/ (scripts/fuzz.sh, docs/reliability.md#fuzzing).
set(fuzz_regression_libs grasp::arm grasp::pipeline grasp::calibrate grasp::refine)
if(GRASP_WITH_TORCH)
  list(APPEND fuzz_regression_libs grasp::detect_net)
endif()
grasp_test(fuzz_regressions_test fuzz_regressions_test.cc ${PROJECT_SOURCE_DIR}/fuzz/harnesses.cc
           LIBS ${fuzz_regression_libs})
target_compile_definitions(fuzz_regressions_test PRIVATE
  GRASP_FUZZ_CALIBRATION="${PROJECT_SOURCE_DIR}/data/calibration/dobot_eye_to_hand.json"
  $<$<BOOL:${GRASP_WITH_TORCH}>:GRASP_FUZZ_WITH_TORCH>)
