cmake_minimum_required(VERSION 3.22)
project(pomona VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_compile_options(-Wall -Wextra)

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Bullet REQUIRED)
find_package(assimp REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TINYXML2 REQUIRED IMPORTED_TARGET tinyxml2)

# Assets are found through this definition, overridable at run time by POMONA_ASSET_DIR.
set(POMONA_ASSET_DIR "${CMAKE_SOURCE_DIR}/assets")
set(POMONA_SOURCE_DIR "${CMAKE_SOURCE_DIR}")

add_subdirectory(common)
add_subdirectory(sim)
add_subdirectory(perception)
add_subdirectory(planning)
add_subdirectory(tools)

enable_testing()
add_subdirectory(tests)
