# Perception without torch: classical detector and grasp estimator, the oracle, point-cloud
# steps, the OctoMap workspace map and the fruit tracker.
pomona_library(perception SOURCES
  detector.cc
  fruit_tracker.cc
  grasp_estimator.cc
  point_cloud.cc
  workspace_map.cc
)
target_link_libraries(pomona_perception PUBLIC pomona::common
                      PRIVATE ${OpenCV_LIBS} octomap octomath)
