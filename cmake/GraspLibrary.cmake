# grasp_library(NAME SOURCES src... [PUBLIC dep...] [PRIVATE dep...] [HEADERS h...])
# One library of the toolkit: target grasp_NAME, alias and export name grasp::NAME, its headers included as
# <grasp/NAME/file.h> from the source tree (through a folder of links in the build tree) and from an installation.
# HEADERS lists the installed headers when not all of the folder's *.h are public.
set(GRASP_BUILD_INCLUDE_DIR "${PROJECT_BINARY_DIR}/include")
file(MAKE_DIRECTORY "${GRASP_BUILD_INCLUDE_DIR}/grasp")
foreach(dir core detect sim refine kinematics calibrate pipeline bench arm)
  if(NOT EXISTS "${GRASP_BUILD_INCLUDE_DIR}/grasp/${dir}")
    file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${dir}" "${GRASP_BUILD_INCLUDE_DIR}/grasp/${dir}" SYMBOLIC)
  endif()
endforeach()

function(grasp_library name)
  cmake_parse_arguments(L "" "DIR" "SOURCES;PUBLIC;PRIVATE;HEADERS" ${ARGN})
  add_library(grasp_${name} ${L_SOURCES})
  add_library(grasp::${name} ALIAS grasp_${name})
  set_target_properties(grasp_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(grasp_${name} PUBLIC
    $<BUILD_INTERFACE:${GRASP_BUILD_INCLUDE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(grasp_${name} PUBLIC ${L_PUBLIC} PRIVATE ${L_PRIVATE})
  install(TARGETS grasp_${name} EXPORT graspTargets
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  if(NOT L_DIR)
    set(L_DIR ${name})
  endif()
  if(L_HEADERS)
    install(FILES ${L_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grasp/${L_DIR})
  else()
    file(GLOB headers "${CMAKE_CURRENT_SOURCE_DIR}/*.h")
    install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/grasp/${L_DIR})
  endif()
endfunction()
