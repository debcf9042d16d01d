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

grasp_test(depth_geometry_test refine/depth_geometry_test.cc LIBS grasp::refine)
grasp_test(refiner_test refine/refiner_test.cc LIBS grasp::refine)
grasp_test(height_map_test refine/height_map_test.cc LIBS grasp::refine)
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

if(GRASP_WITH_TORCH)
  grasp_test(darknet_test net/darknet_test.cc LIBS grasp::detect_net)
  grasp_test(rotation_conv_test net/rotation_conv_test.cc LIBS grasp::detect_net)
  grasp_test(grasp_net_test net/grasp_net_test.cc LIBS grasp::detect_net)
  grasp_test(trainer_test net/trainer_test.cc LIBS grasp::detect_net)
endif()

# End-to-end tests of the grasp command, including agreement with the independent scorer in ../shared/tools.
add_test(NAME cli_end_to_end COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:grasp> ${PROJECT_SOURCE_DIR})
if(GRASP_WITH_TORCH)
  add_test(NAME cli_detector COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_detector_test.sh $<TARGET_FILE:grasp> ${PROJECT_SOURCE_DIR})
endif()

grasp_test(dobot_protocol_test arm/dobot_protocol_test.cc LIBS grasp::arm)
grasp_test(sim_arm_test arm/sim_arm_test.cc LIBS grasp::arm)
add_test(NAME cli_arm COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_arm_test.sh $<TARGET_FILE:grasp>)
add_test(NAME cli_session COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_session_test.sh $<TARGET_FILE:grasp>)
