# Sourced by tools/sanitize and tools/fuzz: the sanitizers' options and suppressions.
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$here/sanitizer/ubsan.supp"
export LSAN_OPTIONS="suppressions=$here/sanitizer/lsan.supp:print_suppressions=0"
# The sanitizers slow a physics episode about threefold: tests that time an episode out scale by this.
export POMONA_TEST_TIME_SCALE=4
# Tests that cannot run under the sanitizers, with the reason in docs/robustness.md:
# the installed-package consumer and the Python bindings load the sanitized libraries into
# programs built without the sanitizer runtime (a separate CMake project, Debian's python3).
export POMONA_SAN_SKIP='^(package\.install_and_consume|python\.|tools\.field_figures)'
