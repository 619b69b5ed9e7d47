add_library(pomona_common
  atomic_file.cc
  camera.cc
  grasp_geometry.cc
  robot.cc
  robot_model.cc
  config.cc
  rng.cc
  scenario.cc
)
add_library(pomona::common ALIAS pomona_common)
target_include_directories(pomona_common PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(pomona_common PUBLIC POMONA_ASSET_DIR="${POMONA_ASSET_DIR}")
target_link_libraries(pomona_common PUBLIC Eigen3::Eigen yaml-cpp spdlog::spdlog)
