add_executable(grasp main.cc app_util.cc cmd_data.cc cmd_eval.cc cmd_detect.cc cmd_refine.cc cmd_bench_detect.cc cmd_train.cc cmd_plan.cc cmd_calibrate.cc cmd_arm.cc cmd_frames.cc cmd_bench_real.cc)
target_include_directories(grasp PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(grasp PRIVATE grasp::core grasp::detect grasp::detect_net grasp::sim grasp::refine
                      grasp::calibrate grasp::pipeline grasp::arm CLI11::CLI11)
target_compile_definitions(grasp PRIVATE GRASP_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
