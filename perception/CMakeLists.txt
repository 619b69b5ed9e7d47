# Perception layer: detectors, grasp estimators, OctoMap workspace map (later issues).
# Until then it is an interface target so that tools can already link against it.
add_library(pomona_perception INTERFACE)
add_library(pomona::perception ALIAS pomona_perception)
target_link_libraries(pomona_perception INTERFACE pomona::common)
