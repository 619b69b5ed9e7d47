include(GoogleTest)
# Listing a test binary at build time loads libtorch for some; on a loaded 2-core machine that
# can take longer than the default 5 s, which fails the link step: every binary gets 60 s.
#
# Labels: unit (milliseconds to a second each, no physics episode: `tools/test -L unit`),
# integration (physics, rendering, networks, the CLI, the installed package) and slow (minutes;
# skipped unless POMONA_SLOW_TESTS=1).

# pomona_test(NAME LABEL SOURCES... LIBS ...): a GoogleTest binary whose tests carry LABEL.
function(pomona_test name label)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_definitions(${name} PRIVATE POMONA_SOURCE_DIR="${POMONA_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
endfunction()

find_package(Threads REQUIRED)

pomona_test(pomona_common_tests unit
  SOURCES common/atomic_file_test.cc common/config_test.cc common/png_file_test.cc common/grasp_geometry_test.cc common/rng_test.cc
          common/system_memory_test.cc
  LIBS pomona::common)
pomona_test(pomona_sim_unit_tests unit
  SOURCES sim/coco_rle_test.cc sim/colour_camera_test.cc sim/d435_noise_test.cc sim/lighting_test.cc
          sim/memory_estimate_test.cc sim/orchard_generator_test.cc sim/stem_pendulum_test.cc
  LIBS pomona::sim)
pomona_test(pomona_sim_tests integration
  SOURCES sim/dataset_writer_test.cc sim/orchard_export_test.cc sim/renderer_test.cc sim/sim_robot_test.cc
          sim/world_test.cc
  LIBS pomona::sim pomona::planning assimp::assimp PkgConfig::TINYXML2 ${BULLET_LIBRARIES})
# The robot tests look into the world's Bullet objects (sim/world_impl.h) to measure gaps.
target_include_directories(pomona_sim_tests PRIVATE ${BULLET_INCLUDE_DIRS})
pomona_test(pomona_planning_tests unit
  SOURCES planning/collision_world_test.cc planning/motion_planner_test.cc planning/pick_geometry_test.cc
          planning/trajectory_timing_test.cc planning/urdf_loader_test.cc planning/ur5_ik_test.cc
  LIBS pomona::planning Threads::Threads)
pomona_test(pomona_perception_unit_tests unit
  SOURCES perception/fruit_tracker_test.cc perception/grasp_estimator_test.cc perception/point_cloud_test.cc
          perception/workspace_map_test.cc
  LIBS pomona::perception octomap octomath)
pomona_test(pomona_perception_tests integration
  SOURCES perception/detector_test.cc
  LIBS pomona::perception pomona::sim)
pomona_test(pomona_a3n_tests integration
  SOURCES perception/a3n_test.cc perception/a3n_eval_test.cc
  LIBS pomona::a3n pomona::sim)
pomona_test(pomona_harvest_tests unit
  SOURCES harvest/harvest_loop_test.cc
  LIBS pomona::harvest)
pomona_test(pomona_episode_unit_tests unit
  SOURCES episode/batch_test.cc episode/compare_test.cc episode/judge_test.cc episode/report_test.cc
  LIBS pomona::episode)
pomona_test(pomona_episode_tests integration
  SOURCES episode/episode_test.cc episode/reachability_test.cc episode/pick_test.cc episode/stepped_episode_test.cc
  LIBS pomona::episode)

# The CLI's contracts: exit codes and messages.
set(EXPECT ${CMAKE_CURRENT_SOURCE_DIR}/tools/expect_exit.sh)
set(POMONA $<TARGET_FILE:pomona>)
set(DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
foreach(s quickstart paper_fankhauser trellis v_trellis)
  add_test(NAME cli.validate.${s}
           COMMAND ${EXPECT} 0 "ok" ${POMONA} validate ${PROJECT_SOURCE_DIR}/scenarios/${s}.yaml)
endforeach()
add_test(NAME cli.validate.typo_key COMMAND ${EXPECT} 2
         "orchard.fruit.per_tre: unknown key" ${POMONA} validate ${DATA}/typo_key.yaml)
add_test(NAME cli.validate.negative_count COMMAND ${EXPECT} 2
         "orchard.fruit.per_tree: -5 is out of range" ${POMONA} validate ${DATA}/negative_count.yaml)
add_test(NAME cli.validate.string_number COMMAND ${EXPECT} 2
         "orchard.spacing_m: 'wide' is not a number" ${POMONA} validate ${DATA}/string_number.yaml)
add_test(NAME cli.validate.bad_set COMMAND ${EXPECT} 2 "--set orchard.trees=many: orchard.trees"
         ${POMONA} validate ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --set orchard.trees=many)
add_test(NAME cli.validate.missing_file COMMAND ${EXPECT} 2 "scenario file not found"
         ${POMONA} validate ${DATA}/does_not_exist.yaml)
add_test(NAME cli.orchard.missing_file COMMAND ${EXPECT} 2 "scenario file not found"
         ${POMONA} orchard ${DATA}/does_not_exist.yaml)
add_test(NAME cli.orchard.bad_mesh_extension COMMAND ${EXPECT} 2 "unsupported extension"
         ${POMONA} orchard ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml
         --mesh ${CMAKE_CURRENT_BINARY_DIR}/cli_out/orchard.xyz)
add_test(NAME cli.orchard.exports COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/orchard_exports.sh
         ${POMONA} ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml
         ${CMAKE_CURRENT_BINARY_DIR}/cli_out)
add_test(NAME cli.help COMMAND ${EXPECT} 0 "orchard" ${POMONA} --help)
add_test(NAME cli.render_and_dataset COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/render_dataset.sh
         ${POMONA} ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml
         ${CMAKE_CURRENT_BINARY_DIR}/cli_render)
add_test(NAME cli.render.bad_camera COMMAND ${EXPECT} 2 "--camera"
         ${POMONA} render ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --camera side --out x)
add_test(NAME cli.render.bad_pose COMMAND ${EXPECT} 2 "--pose 1,2: expected x,y,z"
         ${POMONA} render ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --pose 1,2
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_bad_pose)
# pomona dataset --jobs: the same files for any J, after SIGKILL and resume, after SIGINT.
add_test(NAME cli.dataset.jobs
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/dataset_jobs.sh ${POMONA}
         ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_dataset_jobs)
set_tests_properties(cli.dataset.jobs PROPERTIES LABELS integration TIMEOUT 600)
# The field-condition figure scripts (tools/experiments) on a dataset of every condition.
add_test(NAME tools.field_figures
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/field_figures.sh ${POMONA} ${POMONA_PYTHON} ${PROJECT_SOURCE_DIR}
         ${CMAKE_CURRENT_BINARY_DIR}/tools_field_figures)
set_tests_properties(tools.field_figures PROPERTIES LABELS integration TIMEOUT 300
  ENVIRONMENT MPLBACKEND=Agg PASS_REGULAR_EXPRESSION "field figures: dusk median")
add_test(NAME cli.dataset.bad_split COMMAND ${EXPECT} 2 "fractions must add up to 1"
         ${POMONA} dataset ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --frames 2
         --split train:0.5 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_bad_split)
add_test(NAME cli.render.no_egl COMMAND ${CMAKE_COMMAND} -E env
         __EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent.json ${EXPECT} 1 "renderer: no EGL display"
         ${POMONA} render ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_no_egl)


add_test(NAME cli.pick.json COMMAND ${EXPECT} 0 "\"outcome\":.*\"phase_s\":"
         ${POMONA} pick ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --fruit 1 --oracle --json)
add_test(NAME cli.pick.all_planned COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/pick_all.sh ${POMONA}
         ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml 1123 60)
add_test(NAME cli.pick.bad_fruit COMMAND ${EXPECT} 2 "--fruit 999"
         ${POMONA} pick ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --fruit 999 --oracle)
add_test(NAME cli.plan_bench.deterministic
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/plan_bench_determinism.sh ${POMONA}
         ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_plan_bench)
add_test(NAME cli.plan_bench.bad_planner COMMAND ${EXPECT} 2 "unknown planner 'Nope'"
         ${POMONA} plan-bench ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --planners Nope
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_plan_bench_bad)


# pomona run: determinism, --expect gating, bad input.
add_test(NAME cli.run.deterministic
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/run_determinism.sh ${POMONA}
         ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_run)
add_test(NAME cli.run.record
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/run_record.sh ${POMONA}
         ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_run_record)
add_test(NAME cli.run.expect_missed COMMAND ${EXPECT} 3 "expect success_rate>=1.01 +MISSED"
         ${POMONA} run ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --expect success_rate>=1.01
         --expect fruits_total>=1 --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_expect)
add_test(NAME cli.run.expect_met COMMAND ${EXPECT} 0 "expect cycle_time_s.median<=1000 +met"
         ${POMONA} run ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --expect cycle_time_s.median<=1000
         --set strategy.kind=global --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_met)
add_test(NAME cli.run.expect_unknown_key COMMAND ${EXPECT} 2 "the report has no key 'succes_rate'"
         ${POMONA} run ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --expect succes_rate>=0.5
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_bad)
add_test(NAME cli.run.expect_malformed COMMAND ${EXPECT} 2 "expected KEY>=VALUE or KEY<=VALUE"
         ${POMONA} run ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --expect success_rate=0.5
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_bad)
# pomona run's workers: the same episodes whatever --jobs, resume after kill -9, crashes and hangs
# recorded apart, shards merged into the single run's report.
foreach(check baseline jobs resume faults merge compare report slurm)
  add_test(NAME cli.batch.${check} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/run_batch.sh ${POMONA}
           ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_batch ${check})
  # They share DIR (the baseline and the runs some checks reuse): one at a time.
  set_tests_properties(cli.batch.${check} PROPERTIES RESOURCE_LOCK cli_batch_dir)
  if(check STREQUAL baseline)
    set_tests_properties(cli.batch.baseline PROPERTIES FIXTURES_SETUP batch_baseline)
  else()
    set_tests_properties(cli.batch.${check} PROPERTIES FIXTURES_REQUIRED batch_baseline)
  endif()
endforeach()
# The A3N harvest bar: paper_fankhauser's ten seeded episodes, A3N and global-to-local (the
# defaults), at least 80 % of all fruit in reach harvested. About 4 minutes on two cores: slow.
add_test(NAME acceptance.harvest.a3n_paper_fankhauser
         COMMAND ${POMONA} run ${PROJECT_SOURCE_DIR}/scenarios/paper_fankhauser.yaml --episodes 10
         --expect success_rate>=0.8 --out ${CMAKE_CURRENT_BINARY_DIR}/acceptance_harvest)
set_tests_properties(acceptance.harvest.a3n_paper_fankhauser PROPERTIES LABELS slow TIMEOUT 3600)
add_test(NAME cli.run.a3n_missing_weights COMMAND ${EXPECT} 2 "model file not found: ${DATA}/none.pt"
         ${POMONA} run ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --set perception.kind=a3n
         --set perception.a3n_rpn_model=${DATA}/none.pt --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_bad)
add_test(NAME cli.run.a3n_corrupt_weights COMMAND ${EXPECT} 2 "typo_key.yaml is not a usable A3N RPN model"
         ${POMONA} run ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --set perception.kind=a3n
         --set perception.a3n_rpn_model=${DATA}/typo_key.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_bad)
add_test(NAME cli.train.not_a_dataset COMMAND ${EXPECT} 2 "no dataset.json"
         ${POMONA} train rpn --data ${DATA} --out ${CMAKE_CURRENT_BINARY_DIR}/cli_train/m.pt)
add_test(NAME cli.train.bad_backbone COMMAND ${EXPECT} 2 "--backbone"
         ${POMONA} train rpn --data ${DATA} --backbone vgg --out ${CMAKE_CURRENT_BINARY_DIR}/cli_train/m.pt)
add_test(NAME cli.eval.corrupt_weights COMMAND ${EXPECT} 2 "typo_key.yaml is not a usable A3N RPN model"
         ${POMONA} eval --data ${DATA} --methods a3n --grasp ${DATA}/typo_key.yaml
         --rpn ${DATA}/typo_key.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/cli_eval)
# kill -9 at a dozen seeded moments of pomona dataset, train and run: no half-written file, and
# --resume finishes with the uninterrupted run's files.
foreach(what dataset train run)
  add_test(NAME cli.kill_resume.${what} COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/kill_resume.sh ${POMONA}
           ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_kill_${what} ${what})
  set_tests_properties(cli.kill_resume.${what} PROPERTIES LABELS integration TIMEOUT 900)
endforeach()
# A full disk (a small tmpfs the test mounts: root only, skipped otherwise) under a report, a
# dataset, a checkpoint and a recording.
add_test(NAME cli.full_disk COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/full_disk.sh ${POMONA}
         ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_full_disk)
set_tests_properties(cli.full_disk PROPERTIES LABELS integration TIMEOUT 900 SKIP_RETURN_CODE 77)
# The largest scenario the ranges allow, refused up front with the memory it would need.
add_test(NAME cli.limits.largest_refused COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/limits.sh ${POMONA}
         ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_limits)
set_tests_properties(cli.limits.largest_refused PROPERTIES LABELS integration TIMEOUT 300)
add_test(NAME cli.train_and_eval COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/train_eval.sh
         ${POMONA} ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_train_eval)
add_test(NAME cli.run.bad_strategy COMMAND ${EXPECT} 2 "strategy.kind"
         ${POMONA} run ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --set strategy.kind=random
         --out ${CMAKE_CURRENT_BINARY_DIR}/cli_run_bad)
add_test(NAME cli.run.unwritable_out COMMAND ${EXPECT} 2 "cannot create output folder"
         ${POMONA} run ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml --out /proc/pomona_no_such_dir)


# Every command-line test not labelled above: integration, but the quick checks of bad input.
get_property(cli_tests DIRECTORY PROPERTY TESTS)
foreach(t ${cli_tests})
  get_test_property(${t} LABELS labels)
  if(labels)
    continue()
  elseif(t MATCHES "^cli\\.(validate\\.|help$)")
    set_tests_properties(${t} PROPERTIES LABELS unit)
  else()
    set_tests_properties(${t} PROPERTIES LABELS integration)
  endif()
endforeach()

# The installed package: cmake --install, a separate project built against it, one episode.
add_test(NAME package.install_and_consume
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/install_consumer.sh ${CMAKE_BINARY_DIR}
         ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/package)
set_tests_properties(package.install_and_consume PROPERTIES LABELS integration TIMEOUT 900)

# The layers' include rules.
add_test(NAME structure.layers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/layers.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(structure.layers PROPERTIES LABELS unit)

# Awkward placements (robot in the canopy, out of reach, trees leaning over it): a report with an
# outcome per fruit, no hang or crash.
add_test(NAME cli.run.awkward_placements
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tools/run_robustness.sh ${POMONA}
         ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml ${CMAKE_CURRENT_BINARY_DIR}/cli_run_awkward)
set_tests_properties(cli.run.awkward_placements PROPERTIES LABELS integration TIMEOUT 1800)

# The Python module, with Debian's python3 and pytest, against the CLI of the same build.
add_test(NAME python.pytest COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python
         POMONA_SOURCE_DIR=${PROJECT_SOURCE_DIR} POMONA_CLI=$<TARGET_FILE:pomona>
         ${POMONA_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
set_tests_properties(python.pytest PROPERTIES LABELS integration TIMEOUT 900)

# The Python examples, each on a small quickstart (oracle perception, ten fruit a tree).
set(py_env ${CMAKE_COMMAND} -E env PYTHONPATH=${CMAKE_BINARY_DIR}/python MPLBACKEND=Agg ${POMONA_PYTHON})
set(py_examples ${PROJECT_SOURCE_DIR}/examples/python)
set(py_quickstart ${PROJECT_SOURCE_DIR}/scenarios/quickstart.yaml)
set(py_small --set perception.kind=oracle --set orchard.fruit.per_tree=10)
add_test(NAME python.examples.render_frames
         COMMAND ${py_env} ${py_examples}/render_frames.py ${py_quickstart} --seed 3
                 --out ${CMAKE_CURRENT_BINARY_DIR}/python_examples/frames.png)
set_tests_properties(python.examples.render_frames PROPERTIES LABELS integration TIMEOUT 300
  PASS_REGULAR_EXPRESSION "wrist +rgb \\(480, 640, 3\\) uint8.*wrote .*frames.png")
add_test(NAME python.examples.random_policy
         COMMAND ${py_env} ${py_examples}/random_policy.py ${py_quickstart} --seed 2 ${py_small})
set_tests_properties(python.examples.random_policy PROPERTIES LABELS integration TIMEOUT 600
  PASS_REGULAR_EXPRESSION "random +-?[0-9.]+ +[0-9]+ of [1-9].*harvest loop +-?[0-9.]+ +[1-9][0-9]* of")
add_test(NAME python.examples.planner_sweep
         COMMAND ${py_env} ${py_examples}/planner_sweep.py ${py_quickstart} --planners RRTConnect,RRT
                 --episodes 1 --seed 2 ${py_small})
set_tests_properties(python.examples.planner_sweep PROPERTIES LABELS integration TIMEOUT 600
  PASS_REGULAR_EXPRESSION "RRTConnect +[0-9]+ of [1-9].*RRT +[0-9]+ of [1-9]")
