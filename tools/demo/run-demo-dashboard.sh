#!/bin/sh
# The demo's drive live in the browser: kuupvo-dashboard on 127.0.0.1:8090, and kuupvod replaying the synthetic
# drive at realtime pace, over and over, publishing on LCM on this host (ttl=0: nothing leaves it), until Ctrl-C.
# Called by `make demo-dashboard`; BUILD is the build folder. The drive is rendered once (as by make demo).
set -eu
build="${1:-build}"
bin="$build/bin"
sequence="$build/demo/sequence"
url="udpm://239.255.76.67:7667?ttl=0"
listen="${DASHBOARD_LISTEN:-127.0.0.1:8090}"

if ! ip route get 239.255.76.67 >/dev/null 2>&1; then
    echo "demo-dashboard: this host has no route for LCM's multicast group; add one for loopback:" >&2
    echo "    sudo ip route add 239.255.76.67/32 dev lo" >&2
    exit 1
fi
tools/demo/run-demo.sh "$build" --render-only

"$bin/kuupvo-dashboard" --listen "$listen" --lcm-url "$url" &
dashboard=$!
replay=""
# kuupvod runs in the background so that the trap is heard at once; it stops both.
trap 'kill $dashboard $replay 2>/dev/null; exit 0' INT TERM
sleep 0.5
kill -0 $dashboard 2>/dev/null || { echo "demo-dashboard: kuupvo-dashboard did not start" >&2; exit 1; }
echo "demo-dashboard: open http://$listen/ in a browser; Ctrl-C ends the demo"
while true; do
    "$bin/kuupvod" --replay "$sequence" --pace realtime --lcm-url "$url" --no-progress > /dev/null &
    replay=$!
    wait $replay || true
    echo "demo-dashboard: the drive ended; replaying it again in 5 s (the page marks the pause as stale)"
    sleep 5
done
