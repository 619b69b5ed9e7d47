# Perception layer: detectors, grasp estimators, point-cloud steps, the OctoMap workspace map and
# the fruit tracker.
add_library(pomona_perception
  detector.cc
  fruit_tracker.cc
  grasp_estimator.cc
  perception.cc
  point_cloud.cc
  workspace_map.cc
)
add_library(pomona::perception ALIAS pomona_perception)
target_link_libraries(pomona_perception PUBLIC pomona::common PRIVATE ${OpenCV_LIBS} octomap octomath)

add_subdirectory(a3n)
