# One episode in the simulator and what it yields: scene set-up, the sim robot as the harvest
# loop sees it, the recorder, the outcome judge, reachability, the report, one planned pick and
# plan-bench's queries; batches of episodes in worker processes.
pomona_library(episode PRIVATE_HEADERS pick_logger.h recorder.h SOURCES
  batch.cc
  compare.cc
  episode.cc
  html_report.cc
  judge.cc
  make_perception.cc
  pick.cc
  pick_logger.cc
  plan_bench.cc
  reachability.cc
  recorder.cc
  report.cc
  scene.cc
  scene_points.cc
  sim_harvest_robot.cc
  stepped_episode.cc
)
target_link_libraries(pomona_episode
  PUBLIC pomona::sim pomona::harvest nlohmann_json::nlohmann_json
  PRIVATE pomona::a3n ${OpenCV_LIBS})

# The version and revision PomonaVersion() names, regenerated on every build (cmake/version.cmake).
set(version_header ${CMAKE_BINARY_DIR}/generated/episode/version.h)
add_custom_target(pomona_version_header
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${version_header}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${version_header}
  COMMENT "Pomona version header")
add_dependencies(pomona_episode pomona_version_header)
target_include_directories(pomona_episode PRIVATE ${CMAKE_BINARY_DIR}/generated)
