# One episode in the simulator and what it yields: scene set-up, the sim robot as the harvest
# loop sees it, the recorder, the outcome judge, reachability, the report, one planned pick and
# plan-bench's queries.
pomona_library(episode PRIVATE_HEADERS pick_logger.h recorder.h SOURCES
  episode.cc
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
)
target_link_libraries(pomona_episode
  PUBLIC pomona::sim pomona::harvest nlohmann_json::nlohmann_json
  PRIVATE pomona::a3n ${OpenCV_LIBS})
