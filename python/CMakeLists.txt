# The Python module `grasp` (docs/python.md): pybind11 bindings of the libraries the commands call, as the
# extension grasp/_grasp and the package's pure-Python part (python/grasp/*.py). The build tree holds an importable
# copy in build/python/grasp (the tests put build/python on PYTHONPATH); `cmake --install` puts the package in
# <prefix>/lib/python3/dist-packages/grasp and the shipped data it finds in <prefix>/share/grasp/data.
#
# The interpreter is Debian's /usr/bin/python3 when it is there (its python3-pybind11, python3-numpy and
# python3-pytest are the packages scripts/debian-packages.txt installs); -DPython_EXECUTABLE=... chooses another.
if(NOT Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
find_package(Python 3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "GRASP_PYTHON: pybind11 not found: install pybind11-dev python3-pybind11 python3-numpy "
                      "(bash scripts/setup.sh --deps-only), or configure with -DGRASP_PYTHON=OFF")
endif()

set(GRASP_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/grasp)
# NO_EXTRAS: without pybind11's link-time optimisation and stripping (minutes of serial LTO linking for nothing
# measurable: the work is in the static libraries it links), with its hidden visibility set here.
pybind11_add_module(grasp_python MODULE NO_EXTRAS src/module.cc src/convert.cc src/bind_core.cc src/bind_detect.cc
                    src/bind_refine.cc src/bind_calibrate.cc src/bind_data.cc)
set_target_properties(grasp_python PROPERTIES OUTPUT_NAME _grasp LIBRARY_OUTPUT_DIRECTORY ${GRASP_PYTHON_DIR}
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(grasp_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(grasp_python PRIVATE grasp::core grasp::detect grasp::sim grasp::refine grasp::calibrate
                      grasp::pipeline nlohmann_json::nlohmann_json)
target_compile_definitions(grasp_python PRIVATE GRASP_VERSION="${PROJECT_VERSION}"
                           GRASP_SOURCE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# The network: the REM model through detect/net's torch-free interface (inference.h), or, without it, a detector
# that raises grasp.NotBuiltError.
if(GRASP_WITH_TORCH)
  target_sources(grasp_python PRIVATE src/network.cc)
  target_link_libraries(grasp_python PRIVATE grasp::detect_net)
  target_compile_definitions(grasp_python PRIVATE GRASP_WITH_NETWORK)
else()
  target_sources(grasp_python PRIVATE src/network_off.cc)
endif()

# The package's Python files beside the extension, copied whenever one changes (`cmake --build` shows an edit).
file(GLOB grasp_python_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/grasp/*.py)
set(grasp_python_copies)
foreach(f ${grasp_python_files})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${GRASP_PYTHON_DIR}/${name} COMMAND ${CMAKE_COMMAND} -E copy ${f} ${GRASP_PYTHON_DIR}/${name}
                     DEPENDS ${f} COMMENT "Copying python/grasp/${name}")
  list(APPEND grasp_python_copies ${GRASP_PYTHON_DIR}/${name})
endforeach()
add_custom_target(grasp_python_files ALL DEPENDS ${grasp_python_copies})
add_dependencies(grasp_python grasp_python_files)

set(GRASP_PYTHON_INSTALL_DIR lib/python3/dist-packages/grasp CACHE STRING
    "Where cmake --install puts the package, under the prefix")
install(TARGETS grasp_python LIBRARY DESTINATION ${GRASP_PYTHON_INSTALL_DIR})
install(FILES ${grasp_python_files} DESTINATION ${GRASP_PYTHON_INSTALL_DIR})
# What the module finds where it is installed (grasp.data_dir()), PREFIX/share/grasp/data, is installed with the
# command (apps/CMakeLists.txt).

# The module's tests (python/tests, Debian's python3-pytest): each binding against its command's output on the same
# input, the errors, the no-copy paths, two threads. The build tree's package first on the path; the command to
# compare with is this build's grasp.
if(GRASP_BUILD_TESTS)
  add_test(NAME python_module
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_module PROPERTIES
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;GRASP_EXE=$<TARGET_FILE:grasp>;PYTHONDONTWRITEBYTECODE=1"
    TIMEOUT 1500)
endif()
