# Benchmarks (Google Benchmark): figures for docs/benchmarks.md, never run by ctest.
add_executable(pomona_bench_physics physics_bench.cc)
target_compile_definitions(pomona_bench_physics PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_bench_physics PRIVATE pomona::sim benchmark::benchmark)

add_executable(pomona_bench_render render_bench.cc)
target_compile_definitions(pomona_bench_render PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_bench_render PRIVATE pomona::sim benchmark::benchmark)

add_executable(pomona_bench_ik ik_bench.cc)
target_link_libraries(pomona_bench_ik PRIVATE pomona::planning benchmark::benchmark)

add_executable(pomona_bench_collision collision_bench.cc)
target_compile_definitions(pomona_bench_collision PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_bench_collision PRIVATE pomona::episode benchmark::benchmark)

add_executable(pomona_bench_a3n a3n_bench.cc)
target_link_libraries(pomona_bench_a3n PRIVATE pomona::a3n benchmark::benchmark)

add_executable(pomona_bench_soak soak_bench.cc)
target_compile_definitions(pomona_bench_soak PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
target_link_libraries(pomona_bench_soak PRIVATE pomona::episode)

add_executable(pomona_bench_trajectory trajectory_bench.cc)
target_link_libraries(pomona_bench_trajectory PRIVATE pomona::planning benchmark::benchmark)
