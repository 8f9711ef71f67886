#!/usr/bin/env bash
# Runs the doctest binary as two processes side by side when the machine has two cores or more: the test binary
# itself runs one test at a time, so a second core would idle. The long rendered-drive and bench tests (about half
# of the run's time) go into one process, every other test into the other. Each process's output is printed whole
# when it ends; the run fails when either fails.
#   usage: run-tests.sh TEST_BIN [doctest arguments...]   (KUUPVO_SOURCE_DIR and KUUPVO_BUILD as for the binary)
set -uo pipefail
bin=${1:?usage: run-tests.sh TEST_BIN [doctest arguments...]}
shift
# Source files of the long tests; doctest's -sf / -sfe match them anywhere in the path.
long_files='*pipeline_synthetic_test.cpp,*run_bench_test.cpp'

if [ "$(nproc)" -lt 2 ]; then
    exec "$bin" "$@"
fi
out=$(mktemp -d "${TMPDIR:-/tmp}/kuupvo-tests.XXXXXX")
trap 'rm -rf "$out"' EXIT
"$bin" -sf="$long_files" "$@" >"$out/long" 2>&1 &
long_pid=$!
"$bin" -sfe="$long_files" "$@" >"$out/rest" 2>&1 &
rest_pid=$!
wait "$rest_pid"; rest_status=$?
wait "$long_pid"; long_status=$?
# Each process closes with "tests: N passed, N failed, N skipped", its skipped counting the other's tests too; the
# run's own closing line adds them up.
echo "=== tests in $long_files (exit $long_status) ==="
grep -v '^tests: ' "$out/long"
echo "=== every other test (exit $rest_status) ==="
grep -v '^tests: ' "$out/rest"
closing() { grep '^tests: ' "$1" | tail -n 1; }
read -r long_passed long_failed long_skipped < <(closing "$out/long" | tr -dc '0-9 ' | xargs)
read -r rest_passed rest_failed rest_skipped < <(closing "$out/rest" | tr -dc '0-9 ' | xargs)
if [ -n "${long_skipped:-}" ] && [ -n "${rest_skipped:-}" ]; then
    total=$((long_passed + long_failed + long_skipped))
    echo "tests: $((long_passed + rest_passed)) passed, $((long_failed + rest_failed)) failed," \
        "$((total - long_passed - long_failed - rest_passed - rest_failed)) skipped"
else
    echo "tests: a test process ended without its closing line (crashed?)"
fi
if [ "$long_status" -ne 0 ] || [ "$rest_status" -ne 0 ]; then
    echo "run-tests: FAILED (long tests: exit $long_status, other tests: exit $rest_status)" >&2
    exit 1
fi
