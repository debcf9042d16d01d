# The network's commands (train, study, study-report, bench detect, detect with a model) are compiled only with
# GRASP_WITH_TORCH; without it cmd_net_off.cc registers the same commands, which exit 2 saying the network was not
# built, and everything else works as before.
# The subcommands are a static library (grasp_app) that main.cc registers; tests/cli_options_test links it to parse
# command lines in-process.
set(grasp_sources app_util.cc cmd_data.cc cmd_eval.cc cmd_detect.cc cmd_refine.cc cmd_plan.cc
    cmd_calibrate.cc cmd_arm.cc cmd_frames.cc cmd_bench_real.cc)
if(GRASP_WITH_TORCH)
  list(APPEND grasp_sources cmd_train.cc cmd_bench_detect.cc)
else()
  list(APPEND grasp_sources cmd_net_off.cc)
endif()
add_library(grasp_app STATIC ${grasp_sources})
target_include_directories(grasp_app PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(grasp_app PUBLIC grasp::core grasp::detect grasp::sim grasp::refine grasp::calibrate
                      grasp::pipeline grasp::arm CLI11::CLI11)
if(GRASP_WITH_TORCH)
  target_link_libraries(grasp_app PUBLIC grasp::detect_net)
endif()
target_compile_definitions(grasp_app PRIVATE GRASP_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
add_executable(grasp main.cc)
target_link_libraries(grasp PRIVATE grasp_app)
