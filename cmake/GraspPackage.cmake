# The installable package: `cmake --install build --prefix P` gives P/include/grasp/..., the libraries and
# P/lib/cmake/grasp/graspConfig.cmake; a user's project then does find_package(grasp) and links grasp::refine etc.
include(CMakePackageConfigHelpers)
set(GRASP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/grasp)
install(EXPORT graspTargets NAMESPACE grasp:: DESTINATION ${GRASP_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/graspConfig.cmake.in
  ${PROJECT_BINARY_DIR}/graspConfig.cmake INSTALL_DESTINATION ${GRASP_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/graspConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/graspConfig.cmake ${PROJECT_BINARY_DIR}/graspConfigVersion.cmake
        DESTINATION ${GRASP_CMAKE_DIR})
