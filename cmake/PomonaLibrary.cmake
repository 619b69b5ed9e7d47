# pomona_library(NAME SOURCES ... [PRIVATE_HEADERS ...]): the library pomona_NAME (alias and
# exported name pomona::NAME) from the listed sources; its folder's headers, less the private
# ones, installed under include/pomona/<folder>/ so includes read "planning/ur5_ik.h" in the build
# tree and in an install alike.
function(pomona_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PRIVATE_HEADERS" ${ARGN})
  add_library(pomona_${name} ${ARG_SOURCES})
  add_library(pomona::${name} ALIAS pomona_${name})
  set_target_properties(pomona_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(pomona_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/pomona>)
  install(TARGETS pomona_${name} EXPORT pomonaTargets
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  file(GLOB headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h)
  foreach(h ${ARG_PRIVATE_HEADERS})
    list(REMOVE_ITEM headers ${CMAKE_CURRENT_SOURCE_DIR}/${h})
  endforeach()
  install(FILES ${headers} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/pomona/${folder})
endfunction()
