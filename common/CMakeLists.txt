# Value types, the Robot and Camera ports, configuration and scenarios, RNG streams, atomic
# files, asset lookup.
pomona_library(common SOURCES
  assets.cc
  atomic_file.cc
  camera.cc
  grasp_geometry.cc
  profile.cc
  robot.cc
  robot_model.cc
  config.cc
  rng.cc
  scenario.cc
  system_memory.cc
)
target_link_libraries(pomona_common PUBLIC Eigen3::Eigen yaml-cpp PRIVATE ${CMAKE_DL_LIBS})
