#!/usr/bin/env bash
# Runs each libFuzzer target of `make fuzz` for a bounded time: run-fuzz.sh BUILD SECONDS TARGET...
# Each starts from its seeds in test/fuzz/corpus/TARGET/ (kept in the tree) and grows its corpus in
# BUILD/fuzz/corpus/TARGET/ (not kept). Prints one line per target (runs, executions per second, corpus size);
# a crash, leak or sanitizer report prints the end of the fuzzer's log, leaves the input as BUILD/fuzz/crash-*,
# and fails the run after the other targets have had their turn.
set -uo pipefail
build=$1 seconds=$2
shift 2
failed=""
for target in "$@"; do
    corpus="$build/fuzz/corpus/$target"
    log="$build/fuzz/$target.log"
    mkdir -p "$corpus"
    "$build/fuzz/bin/$target" -max_total_time="$seconds" -print_final_stats=1 -timeout=10 -rss_limit_mb=2048 \
        -artifact_prefix="$build/fuzz/crash-$target-" "$corpus" "test/fuzz/corpus/$target" > "$log" 2>&1
    status=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    per_second=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log")
    echo "fuzz $target: ${runs:-?} runs in ${seconds} s (${per_second:-?}/s), corpus $(find "$corpus" -type f | wc -l) inputs"
    if [ "$status" -ne 0 ]; then
        tail -n 40 "$log"
        echo "fuzz $target: FAILED (exit $status; input in $build/fuzz/crash-$target-*)"
        failed="$failed $target"
    fi
done
[ -z "$failed" ] || { echo "fuzz: failed:$failed"; exit 1; }
