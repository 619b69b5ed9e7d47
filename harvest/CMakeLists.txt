# The harvest loop and its strategies, over the Robot port and the perception interfaces. No sim.
pomona_library(harvest SOURCES
  harvest_loop.cc
)
target_link_libraries(pomona_harvest PUBLIC pomona::common pomona::perception pomona::planning)
