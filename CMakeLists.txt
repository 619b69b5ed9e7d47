cmake_minimum_required(VERSION 3.22)
project(pomona VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
option(BUILD_SHARED_LIBS "Build Pomona's libraries as shared libraries" ON)
# BUILD_TESTING (from CTest, default ON): the tests, GoogleTest and Google Benchmark, and the
# benchmark and experiment programs. Off for users who only want the libraries and the CLI.
include(CTest)

# The build tree has the install layout: bin/, lib/ and share/pomona/assets (a link to the
# sources' assets), so programs find their assets the same way built and installed.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/pomona)
file(CREATE_LINK ${CMAKE_SOURCE_DIR}/assets ${CMAKE_BINARY_DIR}/share/pomona/assets SYMBOLIC)

add_compile_options(-Wall -Wextra)

# A sanitizer build of the tests, in a build folder of its own (tools/sanitize): address;undefined,
# or thread. POMONA_FUZZ (clang only) adds libFuzzer's coverage instrumentation to everything and
# builds the fuzz targets of fuzz/, so one build folder serves the sanitized tests and the fuzzers.
set(POMONA_SANITIZE "" CACHE STRING "sanitizers for a test build: address;undefined or thread (empty: none)")
option(POMONA_FUZZ "Build the libFuzzer targets of fuzz/ (clang)" OFF)
if(POMONA_SANITIZE)
  string(REPLACE ";" "," pomona_sanitizers "${POMONA_SANITIZE}")
  add_compile_options(-fsanitize=${pomona_sanitizers} -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=${pomona_sanitizers})
endif()
if(POMONA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "POMONA_FUZZ needs clang (CMAKE_CXX_COMPILER=clang++-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Bullet REQUIRED)
find_package(assimp REQUIRED)
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
find_package(octomap REQUIRED)
find_package(fcl REQUIRED)
find_package(ompl REQUIRED)
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio ximgproc)
find_package(PNG REQUIRED)
find_package(Torch REQUIRED)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  find_package(benchmark REQUIRED)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)
endif()

set(POMONA_SOURCE_DIR "${CMAKE_SOURCE_DIR}")  # tests and benchmarks read scenarios/ from here
include(cmake/PomonaLibrary.cmake)

add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(perception/a3n)
add_subdirectory(planning)
add_subdirectory(harvest)
add_subdirectory(episode)
add_subdirectory(tools)
add_subdirectory(python)

# The package: libraries, headers, assets, the pomona binary and the CMake config.
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pomona/assets)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pomona/scenarios)
set(POMONA_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/pomona)
install(EXPORT pomonaTargets NAMESPACE pomona:: DESTINATION ${POMONA_CMAKE_DIR})
configure_package_config_file(cmake/pomonaConfig.cmake.in ${CMAKE_BINARY_DIR}/pomonaConfig.cmake
                              INSTALL_DESTINATION ${POMONA_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/pomonaConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/pomonaConfig.cmake ${CMAKE_BINARY_DIR}/pomonaConfigVersion.cmake
        DESTINATION ${POMONA_CMAKE_DIR})

if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(POMONA_FUZZ)
  add_subdirectory(fuzz)
endif()
