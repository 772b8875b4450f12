#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (the asan preset: clang,
# RelWithDebInfo -O1, every library, program and test instrumented; the programs the tests start as child
# processes are the instrumented ones too). Any report fails the test that triggered it: UBSan aborts on the
# first finding, ASan on the first error and on leaks at exit. The same build holds the fuzzers
# (scripts/fuzz.sh). Usage: scripts/sanitizer_test.sh [ctest args...]   (GRCONV_JOBS: build/test parallelism)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=$root/build/asan
jobs=${GRCONV_JOBS:-2}
start=$SECONDS
[[ -f "$build/build.ninja" ]] || cmake --preset asan >/dev/null
cmake --build "$build" -j "$jobs"
echo "sanitizer_test: built in $((SECONDS - start)) s"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --test-dir "$build" --output-on-failure -j "$jobs" --timeout 900 "$@"
echo "sanitizer_test: passed in $((SECONDS - start)) s"
