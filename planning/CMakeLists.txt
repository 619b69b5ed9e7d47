# Kinematics, IK, the collision world, planners, trajectory timing, pick geometry. No perception.
pomona_library(planning SOURCES
  collision_world.cc
  motion_planner.cc
  pick_geometry.cc
  trajectory_timing.cc
  urdf_loader.cc
  ur5_ik.cc
)
target_link_libraries(pomona_planning
  PUBLIC pomona::common
  PRIVATE urdfdom::urdfdom_model console_bridge::console_bridge assimp::assimp fcl octomap octomath
          ${OMPL_LIBRARIES})
target_include_directories(pomona_planning PRIVATE ${OMPL_INCLUDE_DIRS})
