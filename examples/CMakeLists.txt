# A user's own project using the installed toolkit:
#   cmake -S examples -B build/examples -DCMAKE_PREFIX_PATH=<install prefix> && cmake --build build/examples
cmake_minimum_required(VERSION 3.22)
project(grasp_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(grasp 0.1 REQUIRED)
add_executable(refine_and_plan refine_and_plan.cc)
target_link_libraries(refine_and_plan PRIVATE grasp::refine grasp::calibrate grasp::pipeline)
