# Planning layer: kinematics, collision world, OMPL planners, strategies (later issues).
add_library(pomona_planning INTERFACE)
add_library(pomona::planning ALIAS pomona_planning)
target_link_libraries(pomona_planning INTERFACE pomona::common pomona::perception)
