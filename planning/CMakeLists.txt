add_library(pomona_planning
  collision_world.cc
  urdf_loader.cc
  ur5_ik.cc
)
add_library(pomona::planning ALIAS pomona_planning)
target_link_libraries(pomona_planning
  PUBLIC pomona::common pomona::perception
  PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge fcl octomap octomath)
