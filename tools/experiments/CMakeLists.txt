# Experiment programs behind figures in docs/ (label resolution, grasp observability) and the
# generator of the UR5's visual meshes.
add_executable(pomona_make_robot_meshes make_robot_meshes.cc)
target_compile_definitions(pomona_make_robot_meshes PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_make_robot_meshes PRIVATE pomona::sim)

add_executable(pomona_label_resolution label_resolution.cc)
target_compile_definitions(pomona_label_resolution PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_label_resolution PRIVATE pomona::sim)

add_executable(pomona_grasp_observability grasp_observability.cc)
target_compile_definitions(pomona_grasp_observability PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_grasp_observability PRIVATE pomona::a3n pomona::sim CLI11::CLI11)
