#!/bin/sh
# The main job on the built-in default: render a short synthetic lunar-analogue drive with kuupvo-synth (once; it is
# kept in build/demo/sequence), run kuupvod on it at realtime pace publishing its poses and status on LCM while
# kuupvo-listen receives them, then measure the estimate against the exact ground truth with kuupvo-eval and draw
# the trajectory plot. Called by `make demo`; BUILD is the build folder. kuupvod also writes the annotated replay,
# every processed frame with its features and state, to build/demo/annotated.mp4.
#   run-demo.sh BUILD                 the whole demo
#   run-demo.sh BUILD --render-only   only the synthetic drive, once (make demo-dashboard replays it)
#
# Where LCM's multicast goes: with a route for LCM's group (any machine with a default route), on this host with
# LCM's default URL (ttl=0: nothing leaves the host; kuupvo-spy would see it too). Without one, as root, inside a
# private network namespace whose loopback carries the group. Otherwise into an LCM log file (LCM's file provider),
# which lcm-logplayer can replay later.
set -eu
build="${1:-build}"
bin="$build/bin"
demo="$build/demo"
sequence="$demo/sequence"
url="udpm://239.255.76.67:7667?ttl=0"

# kuupvo-listen first (it says when it is subscribed), then kuupvod at realtime pace; the listener ends with
# kuupvod's last status and reports whether every processed frame's pose arrived.
run_daemon() {
    ready="$demo/listener.ready"
    rm -f "$ready"
    "$bin/kuupvo-listen" --lcm-url "$url" --until-stopping --idle-timeout 30 --ready-file "$ready" \
        > "$demo/listen.txt" &
    listener=$!
    tries=0
    while [ ! -e "$ready" ] && [ $tries -lt 100 ]; do sleep 0.1; tries=$((tries + 1)); done
    # kuupvo-record beside it: the run as a recording that `kuupvod --replay ... --as-recorded` repeats exactly.
    rm -rf "$demo/recording"
    "$bin/kuupvo-record" --out "$demo/recording" --lcm-url "$url" --min-free-mb 200 2> "$demo/record.log" &
    recorder=$!
    status=0
    "$bin/kuupvod" --replay "$sequence" --pace realtime --lcm-url "$url" --trajectory "$demo/estimate.tum" \
        --annotated-video "$demo/annotated.mp4" || status=$?
    wait "$listener" || true
    kill -INT "$recorder" 2>/dev/null || true
    wait "$recorder" || echo "demo: kuupvo-record failed: $(tail -1 "$demo/record.log")"
    echo "demo: recorded the run into $demo/recording ($(tail -1 "$demo/record.log" | sed 's/.*: //'));" \
        "replay it exactly with: $bin/kuupvod --replay $demo/recording --as-recorded"
    rm -f "$ready"
    echo "demo: what kuupvo-listen received on LCM:"
    grep -v '^VO_STATUS' "$demo/listen.txt" || true
    return $status
}

if [ "${2:-}" = "--inside-network-namespace" ]; then
    ip link set lo up
    ip link set lo multicast on
    ip route add 239.255.76.67/32 dev lo
    run_daemon
    exit $?
fi

mkdir -p "$demo"
if [ ! -f "$sequence/params.json" ]; then
    echo "demo: rendering the built-in synthetic sequence (a square drive with in-place turns, 640x360 fisheye)"
    rm -rf "$sequence"
    "$bin/kuupvo-synth" --trajectory square --set trajectory.side_m=1 --frames 400 --width 640 --height 360 \
        --out "$sequence"
fi

[ "${2:-}" = "--render-only" ] && exit 0

echo "demo: running kuupvod on it at realtime pace (20 frames a second), publishing on LCM"
if command -v ip >/dev/null 2>&1 && ip route get 239.255.76.67 >/dev/null 2>&1; then
    echo "demo: LCM on this host: $url"
    run_daemon
elif command -v unshare >/dev/null 2>&1 && command -v ip >/dev/null 2>&1 && unshare -n true 2>/dev/null; then
    echo "demo: no route for LCM's multicast group here: LCM runs in a private network namespace ($url)"
    unshare -n "$0" "$build" --inside-network-namespace
else
    url="file://$demo/vo.lcmlog?mode=w"
    echo "demo: no multicast route and no network namespace: LCM writes its messages to $demo/vo.lcmlog"
    "$bin/kuupvod" --replay "$sequence" --pace realtime --lcm-url "$url" --trajectory "$demo/estimate.tum" \
        --annotated-video "$demo/annotated.mp4"
fi

echo "demo: accuracy against the ground truth (SE(3) alignment: the poses are metric, scaled by the camera height and the wheel odometry)"
"$bin/kuupvo-eval" --ref "$sequence/groundtruth.txt" --est "$demo/estimate.tum" --format tum --align se3 \
    --json "$demo/eval.json" --plot "$demo/trajectory.png"
echo "demo: wrote $demo/estimate.tum, $demo/eval.json, the plot $demo/trajectory.png and the annotated replay $demo/annotated.mp4"
