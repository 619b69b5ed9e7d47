# The pomona CLI: one file per subcommand, each a thin call into the layers.
add_executable(pomona
  cmd_compare.cc
  cmd_dataset.cc
  cmd_eval.cc
  cmd_merge.cc
  cmd_orchard.cc
  cmd_pick.cc
  cmd_plan_bench.cc
  cmd_render.cc
  cmd_report.cc
  cmd_run.cc
  cmd_train.cc
  cmd_validate.cc
  main.cc
  memory_check.cc
  progress.cc
  scenario_args.cc
)
# tools/slurm/harvest.sbatch, as the text `pomona run --slurm-script` fills in.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/slurm/harvest.sbatch sbatch_text)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/slurm/harvest.sbatch)
file(CONFIGURE OUTPUT ${CMAKE_BINARY_DIR}/generated/tools/harvest_sbatch.h
     CONTENT "#pragma once\n// Generated from tools/slurm/harvest.sbatch.\ninline constexpr const char* kHarvestSbatch = R\"sbatch(${sbatch_text})sbatch\";\n"
     @ONLY)
target_include_directories(pomona PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
install(PROGRAMS slurm/harvest.sbatch DESTINATION ${CMAKE_INSTALL_DATADIR}/pomona/slurm)
target_link_libraries(pomona PRIVATE pomona::episode pomona::a3n CLI11::CLI11 spdlog::spdlog ${OpenCV_LIBS})
install(TARGETS pomona RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

if(BUILD_TESTING)
  add_subdirectory(bench)
  add_subdirectory(experiments)
endif()
