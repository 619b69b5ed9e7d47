# Perception layer: detectors, grasp estimators, point-cloud steps, the OctoMap workspace map, the
# fruit tracker, and A3N (a3n/: the networks, their training, the dataset reader; the only files
# that include torch).
add_library(pomona_perception
  detector.cc
  fruit_tracker.cc
  grasp_estimator.cc
  perception.cc
  point_cloud.cc
  workspace_map.cc
  a3n/a3n_perception.cc
  a3n/dataset.cc
  a3n/evaluation.cc
  a3n/grasp_train.cc
  a3n/grasp_net.cc
  a3n/rpn_net.cc
  a3n/rpn_train.cc
  a3n/training.cc
)
add_library(pomona::perception ALIAS pomona_perception)
target_link_libraries(pomona_perception PUBLIC pomona::common ${TORCH_LIBRARIES}
                      PRIVATE ${OpenCV_LIBS} octomap octomath nlohmann_json::nlohmann_json)
