# The pomona CLI: one file per subcommand, each a thin call into the layers.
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
  progress.cc
  scenario_args.cc
)
target_include_directories(pomona PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(pomona PRIVATE pomona::episode pomona::a3n CLI11::CLI11 spdlog::spdlog ${OpenCV_LIBS})
install(TARGETS pomona RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(BUILD_TESTING)
  add_subdirectory(bench)
  add_subdirectory(experiments)
endif()
