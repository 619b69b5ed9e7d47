# Sourced by tools/sanitize and tools/fuzz: the sanitizers' options and suppressions.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$here/sanitizer/ubsan.supp"
export LSAN_OPTIONS="suppressions=$here/sanitizer/lsan.supp:print_suppressions=0"
# Tests left out of the sanitized run (docs/robustness.md): the installed-package consumer and the
# Python bindings load the sanitized libraries into programs built without the sanitizer runtime
# (a separate CMake project, Debian's python3); the many-episode workflows of run, pick and kill
# (batches, shards, Slurm, browsers, a dozen kills) repeat the episodes the episode tests run
# under the sanitizers, at a cost CI's time cannot hold, and run in the plain build's suite. The
# limits test caps the address space (ulimit -v), which AddressSanitizer's shadow memory exceeds.
# Two tests that run whole episodes through several Mesa contexts pass, but LeakSanitizer's scan
# at their exit faults ("Tracer caught signal 11") on the driver's threads: they run under ASan
# and UBSan without that scan. So do the full-disk test (eight processes that render: run
# workers, datasets, a recording) and `pomona pick` to JSON (one process that renders a whole
# pick), where the same fault strikes often enough to outlast the retries.
export POMONA_SAN_NO_LEAK_SCAN='^(HarvestEpisodeTest\.AnEpisodeGivesWhatItGivesAloneWhateverRanBefore|SteppedEpisodeTest\.TheLoopsOwnChoicesGiveRunEpisodesEpisode|cli\.full_disk|cli\.pick\.json)$'
export POMONA_SAN_SKIP='^(package\.install_and_consume|python\.|tools\.field_figures|cli\.batch\.|cli\.pick\.all_planned|cli\.kill_resume\.|cli\.limits\.)'
# ThreadSanitizer (tools/sanitize --thread): the tests of the code that runs threads.
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$here/sanitizer/tsan.supp${TSAN_OPTIONS:+:$TSAN_OPTIONS}"
export POMONA_TSAN_TESTS='^(CollisionWorldTest\.|MotionPlannerTest\.|SteppedEpisodeTest\.|HarvestEpisodeTest\.|A3n|ShardTest\.|RunFolderTest\.|cli\.batch\.(baseline|jobs|faults))'
