# What the subcommands share (and the tests exercise).
add_library(pomona_tools STATIC
  harvest_episode.cc
  harvest_report.cc
  oracle_pick.cc
  progress.cc
  reachability.cc
  scenario_args.cc
  scene_points.cc
)
add_library(pomona::tools ALIAS pomona_tools)
target_link_libraries(pomona_tools PUBLIC pomona::sim pomona::planning CLI11::CLI11 PRIVATE ${OpenCV_LIBS})

add_executable(pomona
  cmd_dataset.cc
  cmd_eval.cc
  cmd_orchard.cc
  cmd_pick.cc
  cmd_plan_bench.cc
  cmd_render.cc
  cmd_run.cc
  cmd_train.cc
  cmd_validate.cc
  main.cc
)
target_link_libraries(pomona PRIVATE pomona::tools pomona::perception ${OpenCV_LIBS})

add_executable(pomona_bench_physics bench/physics_bench.cc)
target_compile_definitions(pomona_bench_physics PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_bench_physics PRIVATE pomona::sim benchmark::benchmark)

add_executable(pomona_bench_render bench/render_bench.cc)
target_compile_definitions(pomona_bench_render PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_bench_render PRIVATE pomona::sim benchmark::benchmark)

add_executable(pomona_bench_ik bench/ik_bench.cc)
target_link_libraries(pomona_bench_ik PRIVATE pomona::planning benchmark::benchmark)

add_executable(pomona_make_robot_meshes make_robot_meshes.cc)
target_compile_definitions(pomona_make_robot_meshes PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_make_robot_meshes PRIVATE pomona::sim)

add_executable(pomona_bench_collision bench/collision_bench.cc)
target_compile_definitions(pomona_bench_collision PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_bench_collision PRIVATE pomona::tools benchmark::benchmark)

add_executable(pomona_bench_a3n bench/a3n_bench.cc)
target_link_libraries(pomona_bench_a3n PRIVATE pomona::perception benchmark::benchmark)

add_executable(pomona_label_resolution bench/label_resolution.cc)
target_compile_definitions(pomona_label_resolution PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_label_resolution PRIVATE pomona::sim)

add_executable(pomona_grasp_observability bench/grasp_observability.cc)
target_compile_definitions(pomona_grasp_observability PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_grasp_observability PRIVATE pomona::perception pomona::sim CLI11::CLI11)
