# libFuzzer targets, one per reader of outside input (docs/robustness.md). Built with
# POMONA_FUZZ=ON by clang in the sanitizer build folder (tools/sanitize); tools/fuzz runs them
# on their corpora in tests/fuzz/.
set(pomona_fuzz_targets
  scenario=pomona::common
  urdf=pomona::planning
  model_file=pomona::a3n
  dataset=pomona::a3n
  run_folder=pomona::episode
  png=pomona::sim
  coco_rle=pomona::sim)
foreach(entry ${pomona_fuzz_targets})
  string(REPLACE "=" ";" parts ${entry})
  list(GET parts 0 name)
  list(GET parts 1 lib)
  add_executable(${name}_fuzz ${name}_fuzz.cc)
  target_include_directories(${name}_fuzz PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name}_fuzz PRIVATE ${lib})
  target_link_options(${name}_fuzz PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name}_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
