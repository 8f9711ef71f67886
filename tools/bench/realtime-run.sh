#!/bin/sh
# One realtime-pace run of make bench (tools/bench/run-bench.sh): kuupvod replays the synthetic drive at its 20 FPS
# with the default config (but a frame ring of its own) and LCM on, so frames are dropped as on the rover; its --summary-json has the dropped
# frames, overruns and latency, and kuupvo-eval measures the poses it kept.
#   realtime-run.sh [--in-network-namespace] BIN SEQUENCE OUT THREADS LCM_URL
# --in-network-namespace (under unshare -n): first give the private loopback a route for LCM's multicast group.
set -eu
if [ "$1" = --in-network-namespace ]; then
    shift
    ip link set lo up
    ip link set lo multicast on
    ip route add 239.255.76.67/32 dev lo
fi
bin="$1"; sequence="$2"; out="$3"; threads="$4"; url="$5"
printf '{"loop": {"threads": %s}, "frame_ring": {"name": "/kuupvo-bench-%s"}}\n' "$threads" "$$" \
    > "$out/config-t$threads.json"
pin=""
[ "$threads" = 1 ] && pin="taskset -c 0"
$pin "$bin/kuupvod" --config "$out/config-t$threads.json" --replay "$sequence" --pace realtime --lcm-url "$url" \
    --no-progress --trajectory "$out/estimate-t$threads.tum" --summary-json "$out/summary-t$threads.json" \
    > "$out/summary-t$threads.txt" 2> "$out/log-t$threads.txt"
"$bin/kuupvo-eval" --ref "$sequence/groundtruth.txt" --est "$out/estimate-t$threads.tum" --format tum --align sim3 \
    --json "$out/eval-t$threads.json" > /dev/null 2>&1 || rm -f "$out/eval-t$threads.json"
