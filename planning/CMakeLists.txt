add_library(pomona_planning
  collision_world.cc
  motion_planner.cc
  harvest_loop.cc
  pick_geometry.cc
  trajectory_timing.cc
  urdf_loader.cc
  ur5_ik.cc
)
add_library(pomona::planning ALIAS pomona_planning)
target_link_libraries(pomona_planning
  PUBLIC pomona::common pomona::perception
  PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge assimp::assimp fcl octomap octomath
          ${OMPL_LIBRARIES})
target_include_directories(pomona_planning PRIVATE ${OMPL_INCLUDE_DIRS})
