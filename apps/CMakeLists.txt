# The subcommands are static libraries that main.cc registers; tests/cli_options_test links grasp_app (every verb as
# the full command has it) to parse command lines in-process.
#   grasp_app_common  every verb's options and run function but the network's own (train, model, study, ...)
#   grasp_app         grasp_app_common + the network's verbs (cmd_train.cc; libtorch), or,
#                     in a build without the network, grasp_app_common + cmd_net_off.cc (those verbs by name only)
# Executables, one source (main.cc says how they hand a command line to each other):
#   grasp      the small command: runs `plan` itself and hands every other command line over (linked with
#              --as-needed from the static libraries, it loads neither OpenCV's codecs nor its video I/O nor libtorch)
#   grasp-img  every verb but the network's (grasp_app_common + cmd_net_off.cc)
#   grasp-net  every verb, linked with libtorch (only with GRASP_WITH_TORCH)
set(common_sources app_util.cc app_io.cc app_dataset.cc cmd_data.cc cmd_eval.cc cmd_detect.cc cmd_refine.cc cmd_plan.cc
    cmd_calibrate.cc cmd_arm.cc cmd_frames.cc cmd_bench_real.cc)
add_library(grasp_app_common STATIC ${common_sources})
target_include_directories(grasp_app_common PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(grasp_app_common PUBLIC grasp::core grasp::detect grasp::sim grasp::refine grasp::calibrate
                      grasp::pipeline grasp::bench grasp::arm CLI11::CLI11)
target_compile_definitions(grasp_app_common PRIVATE GRASP_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")

add_library(grasp_app_off STATIC cmd_net_off.cc)
target_link_libraries(grasp_app_off PUBLIC grasp_app_common)
add_executable(grasp-img main.cc)
target_link_libraries(grasp-img PRIVATE grasp_app_off)

add_executable(grasp main.cc)
target_compile_definitions(grasp PRIVATE GRASP_TIER_SMALL)
target_link_libraries(grasp PRIVATE grasp_app_common)
target_link_options(grasp PRIVATE -Wl,--as-needed)
# `grasp` is the front of the three: building it builds the others.
add_dependencies(grasp grasp-img)

if(GRASP_WITH_TORCH)
  target_compile_definitions(grasp_app_off PRIVATE GRASP_HANDOVER)
  target_compile_definitions(grasp-img PRIVATE GRASP_HANDOVER)
  target_compile_definitions(grasp PRIVATE GRASP_WITH_NETWORK)
  add_library(grasp_app STATIC cmd_train.cc)
  target_link_libraries(grasp_app PUBLIC grasp_app_common grasp::detect_net)
  add_executable(grasp-net main.cc)
  target_link_libraries(grasp-net PRIVATE grasp_app)
  add_dependencies(grasp grasp-net)
else()
  add_library(grasp_app ALIAS grasp_app_off)
endif()

# cmake --install: the command in PREFIX/bin (the three executables: grasp hands over to the others from its own
# folder) and the shipped data it and the Python module find in PREFIX/share/grasp/data (ShippedDataDir).
install(TARGETS grasp grasp-img RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(GRASP_WITH_TORCH)
  install(TARGETS grasp-net RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/models/rem DESTINATION ${CMAKE_INSTALL_DATADIR}/grasp/data/models)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/calibration ${PROJECT_SOURCE_DIR}/data/grippers
        ${PROJECT_SOURCE_DIR}/data/scenes DESTINATION ${CMAKE_INSTALL_DATADIR}/grasp/data)
