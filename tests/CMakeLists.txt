include(GoogleTest)

# Tests find the real recorded data through the environment variable GRASP_SHARED_DATA at run time (set by .ci/run
# and scripts/test.sh; ../shared/data beside the sources is the fallback). Nothing of it is compiled in.
# grasp_test(name source... [LIBS lib...]): one GoogleTest executable, its tests registered with CTest one by one
# (each still reported and run by name).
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

# One executable per library, its folder of tests/ mirroring the library's folder (one link each instead of one per
# test file: the links were most of the suite's build time). The folders' files are globbed: a new test file in a
# folder needs only a re-configure.
# Only with GRASP_LIBRARY_TESTS (the top CMakeLists.txt says why a configuration may leave them out).
if(GRASP_LIBRARY_TESTS)
  foreach(lib core detect sim refine kinematics calibrate pipeline bench arm)
    file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/*_test.cc)
    grasp_test(${lib}_tests ${sources} LIBS grasp::${lib})
  endforeach()
  target_link_libraries(calibrate_tests PRIVATE grasp::refine)  # plan_end_to_end_test: refined grasps to joints
endif()

if(GRASP_WITH_TORCH)
  # These include detect_net's internal (torch) headers, so they link torch themselves.
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/net/*_test.cc)
  grasp_test(net_tests ${sources} LIBS grasp::detect_net ${TORCH_LIBRARIES} ZLIB::ZLIB)
  target_precompile_headers(net_tests PRIVATE <torch/torch.h>)  # as detect_net: parsed once, not in every file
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
  # detect --camera and bench real: the same top-1 on every masked real frame (one chain, one set of defaults).
  add_test(NAME detect_matches_bench
           COMMAND bash -c "d=\${GRASP_SHARED_DATA:-${PROJECT_SOURCE_DIR}/../shared/data}/rgbd_real/gqcnn_primesense; \
if [ ! -d \$d ]; then echo \"no \$d: skipped\"; [ \"\${CI:-}\" = true ] && exit 1; exit 77; fi; \
t=\$(mktemp -d) && python3 ${PROJECT_SOURCE_DIR}/scripts/detect_matches_bench.py $<TARGET_FILE:grasp> \$d \
${PROJECT_SOURCE_DIR}/data/grippers/wide_parallel_jaw.json \$t; rc=\$?; rm -rf \$t; exit \$rc")
  set_tests_properties(detect_matches_bench PROPERTIES SKIP_RETURN_CODE 77 ENVIRONMENT OMP_NUM_THREADS=2)
  # A real single-node Slurm cluster for the test's length: a tiny study as a job array and its merge, whose report
  # must equal the single-process one (tests/slurm_test.sh; skipped without the daemons, failed so with CI=true).
  add_test(NAME slurm_study COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:grasp>)
  set_tests_properties(slurm_study PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300 COST 50)
  # grasp train over two processes on the loopback: killed and resumed = uninterrupted, a killed rank named.
  add_test(NAME cli_parallel COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_parallel_test.sh $<TARGET_FILE:grasp>)
  set_tests_properties(cli_parallel PROPERTIES TIMEOUT 600 COST 50)
endif()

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
if(GRASP_LIBRARY_TESTS)
  add_test(NAME layering COMMAND python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py ${PROJECT_SOURCE_DIR})
  # Every C++ source laid out as .clang-format says (bash scripts/check_format.sh --fix rewrites them).
  add_test(NAME format COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_format.sh ${PROJECT_SOURCE_DIR})
endif()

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
