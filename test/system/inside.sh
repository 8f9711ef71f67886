#!/bin/sh
# The checks of the system test, inside the VM (run-system-test.sh boots it; units/kuupvo-system-test.service runs
# this once the boot is done). kuupvod was installed with `make install` and enabled before the boot; here it
# meets a real kernel, a real V4L2 device and a real systemd:
#   1. it started at boot and is active (Type=notify: READY arrived) although /dev/video0 does not exist yet, and
#      says camera lost; LCM can receive in it, and an IP filter that stops LCM receiving is reported, not a crash;
#   2. v4l2loopback is loaded and kuupvo-feed plays the first part of the sequence into /dev/video0 at its frame
#      rate while kuupvo-listen records the poses (the host computes the ATE from them);
#   3. the feeder stops: camera lost; it plays the second part: streaming again, with a firewall reset;
#   4. kill -9 of kuupvod: systemd restarts it; SIGTERM (systemctl stop) ends it cleanly; no watchdog restart;
#   5. the V4L2 source against the kernel's vivid driver (formats, a resolution change): kuupvo-tests' vivid cases.
# Every check is a line in out/checks.txt, PASS or FAIL with what was seen.
set -u
share=/mnt/kuupvo
in=$share/in
out=$share/out
# shellcheck disable=SC1091
. "$in/params.env"
checks=$out/checks.txt
: > "$checks"
started=$(cut -d' ' -f1 /proc/uptime)

say() { echo "inside [$(cut -d' ' -f1 /proc/uptime) s]: $*"; }
check() {  # NAME OK(0|1) DETAIL
    if [ "$2" -eq 0 ]; then verdict=PASS; else verdict=FAIL; fi
    echo "$verdict $1: $3" >> "$checks"
    say "$verdict $1: $3"
}
unit() { systemctl show -P "$1" kuupvod.service; }
uptime_s() { cut -d. -f1 /proc/uptime; }
# Polls CONDITION (a shell command) every 0.5 s for at most SECONDS of the VM's clock; true when it held.
wait_until() {
    deadline=$(( $(uptime_s) + $1 ))
    while :; do
        if sh -c "$2"; then return 0; fi
        [ "$(uptime_s)" -lt "$deadline" ] || return 1
        sleep 0.5
    done
}
listen() {  # NAME: kuupvo-listen in the background, recording into out/listen-NAME.txt and out/poses-NAME.tum
    rm -f "/tmp/listen-$1.ready"
    kuupvo-listen --poses --trajectory "$out/poses-$1.tum" --ready-file "/tmp/listen-$1.ready" \
        > "$out/listen-$1.txt" 2>&1 &
    listener=$!
    wait_until 20 "[ -e /tmp/listen-$1.ready ]" || say "kuupvo-listen $1 did not subscribe"
}
stop_listener() {
    kill -TERM "$listener" 2>/dev/null
    wait "$listener" 2>/dev/null
}

say "starting the checks (boot took $(systemd-analyze 2>/dev/null | head -n 1))"
systemd-analyze > "$out/boot-time.txt" 2>&1

# 1. Started at boot, READY, camera missing.
wait_until 60 '[ "$(systemctl show -P ActiveState kuupvod.service)" = active ]'
check boot-active $? "kuupvod.service $(unit ActiveState)/$(unit SubState) after boot (Type=notify: active means READY=1 came)"
journalctl -b -u kuupvod.service -o cat > /tmp/boot-journal.txt
grep -q "ready" /tmp/boot-journal.txt
check ready-logged $? "$(grep -m1 'ready' /tmp/boot-journal.txt)"
wait_until 10 'systemctl show -P StatusText kuupvod.service | grep -q "^camera lost: .*/dev/video0"'
check camera-missing-at-boot $? "STATUS: $(unit StatusText)"
[ "$(unit NRestarts)" = 0 ]
check no-restart-while-missing $? "NRestarts $(unit NRestarts) after $(cut -d' ' -f1 /proc/uptime) s without a camera"

# LCM's receive path: kuupvod's wheel-odometry subscription passed LCM's self test. Where an IP filter keeps LCM
# from receiving, kuupvo-listen says so and exits 1 (LCM 1.3.1 itself would abort in its handle call).
! grep -q "LCM self test failed" /tmp/boot-journal.txt && grep -q "wheel odometry from LCM" /tmp/boot-journal.txt
check lcm-receives $? "$(grep -m1 -e 'LCM self test failed' -e 'wheel odometry' /tmp/boot-journal.txt)"
systemd-run --wait --pipe --quiet -p IPAddressDeny=any -p RuntimeMaxSec=60 /usr/local/bin/kuupvo-listen \
    > "$out/listen-filtered.txt" 2>&1
filtered_rc=$?
[ "$filtered_rc" -eq 1 ] && grep -q "LCM cannot receive" "$out/listen-filtered.txt"
check lcm-filtered-reported $? "kuupvo-listen under IPAddressDeny=any: exit $filtered_rc, $(grep -m1 'cannot' "$out/listen-filtered.txt")"

# 2. The camera appears: v4l2loopback, fed with the first part of the sequence.
# exclusive_caps=0: the node stays an output device while kuupvod holds it open, so the feeder can come back.
modprobe v4l2loopback devices=1 video_nr=0 exclusive_caps=0 max_buffers=4 card_label=kuupvo-feed
check v4l2loopback-loaded $? "$(cat /sys/class/video4linux/video0/name 2>/dev/null) at /dev/video0"
cp -r "$in/sequence" /tmp/sequence
listen a
say "feeding frames 0 to $((FRAMES_A - 1)) at the sequence's rate"
kuupvo-feed --device /dev/video0 --sequence /tmp/sequence --count "$FRAMES_A" --times-log "$out/feed-a.log" \
    > "$out/feed-a.txt" 2>&1
check feed-a $? "$(tail -n 1 "$out/feed-a.txt")"
status_fed=$(unit StatusText)
# 3. The feeder is gone: camera lost, then back with a firewall reset.
wait_until 20 'systemctl show -P StatusText kuupvod.service | grep -q "^camera lost: "'
check camera-lost-when-feeder-stops $? "STATUS before: $status_fed; after: $(unit StatusText)"
grep -q "^VO_STATUS camera lost: " "$out/listen-a.txt"
check camera-lost-on-lcm $? "$(grep -m1 'camera lost' "$out/listen-a.txt")"
stop_listener
[ -s "$out/poses-a.tum" ]
check poses-received $? "$(grep -c '^VO_POSE' "$out/listen-a.txt") VO_POSE messages, $(wc -l < "$out/poses-a.tum") tracked poses"

listen b
say "feeding frames $FRAMES_A to $((FRAMES_A + FRAMES_B - 1))"
kuupvo-feed --device /dev/video0 --sequence /tmp/sequence --first "$FRAMES_A" --count "$FRAMES_B" \
    --times-log "$out/feed-b.log" > "$out/feed-b.txt" 2>&1 &
feeder=$!
wait_until 30 'systemctl show -P StatusText kuupvod.service | grep -q "^\(initialising\|tracking\|lost\): "'
check camera-back $? "STATUS: $(unit StatusText)"
wait_until 30 "grep -q 'VO_POSE .* [1-9][0-9]* resets' '$out/listen-b.txt'"
check firewall-reset-on-return $? "$(grep -m1 'VO_POSE .* [1-9][0-9]* resets' "$out/listen-b.txt")"

wait "$feeder"
check feed-b $? "$(tail -n 1 "$out/feed-b.txt")"

# 4. kill -9: systemd restarts kuupvod, which then finds the camera when it streams again.
pid=$(unit MainPID)
kill -9 "$pid"
wait_until 90 "[ \"\$(systemctl show -P NRestarts kuupvod.service)\" = 1 ] &&
               [ \"\$(systemctl show -P ActiveState kuupvod.service)\" = active ] &&
               [ \"\$(systemctl show -P MainPID kuupvod.service)\" != $pid ]"
check restart-after-kill-9 $? "killed $pid; now MainPID $(unit MainPID), NRestarts $(unit NRestarts), $(unit ActiveState)"
kuupvo-feed --device /dev/video0 --sequence /tmp/sequence --count 100 > "$out/feed-c.txt" 2>&1 &
feeder=$!
wait_until 60 'systemctl show -P StatusText kuupvod.service | grep -q "^\(initialising\|tracking\|lost\): "'
check streaming-after-restart $? "STATUS: $(unit StatusText)"
wait "$feeder"
stop_listener

# SIGTERM through systemd: a clean stop.
systemctl stop kuupvod.service
result="Result=$(unit Result) ExecMainCode=$(unit ExecMainCode) ExecMainStatus=$(unit ExecMainStatus)"
[ "$(unit Result)" = success ] && [ "$(unit ExecMainStatus)" = 0 ]
check sigterm-clean-stop $? "$result"
journalctl -b -u kuupvod.service -o cat > "$out/kuupvod-journal.txt"
grep -q "SIGTERM: stopping" "$out/kuupvod-journal.txt"
check sigterm-logged $? "$(grep -m1 'SIGTERM' "$out/kuupvod-journal.txt")"
journalctl -b -o cat | grep -i "kuupvod.service: Watchdog timeout" > /tmp/watchdog.txt
[ ! -s /tmp/watchdog.txt ] && [ "$(unit NRestarts)" = 1 ]
check no-watchdog-restart $? "watchdog timeouts: $(wc -l < /tmp/watchdog.txt); NRestarts $(unit NRestarts) (the kill -9 only)"

# 5. The V4L2 source against vivid.
modprobe vivid n_devs=1 node_types=0x1 vid_cap_nr=8
check vivid-loaded $? "$(cat /sys/class/video4linux/video8/name 2>/dev/null) at /dev/video8"
KUUPVO_TEST_VIVID=/dev/video8 "$in/kuupvo-tests" -tc='v4l2 vivid*' > "$out/vivid.txt" 2>&1
vivid_rc=$?
# Both vivid cases ran (the other cases are filtered out, not skipped for want of the device).
grep -q 'test cases: *2 | *2 passed | 0 failed' "$out/vivid.txt" || vivid_rc=1
check vivid-v4l2-source $vivid_rc "$(grep 'test cases' "$out/vivid.txt")"

journalctl -b -o short-monotonic > "$out/journal.txt" 2>&1
dmesg > "$out/dmesg.txt" 2>&1
now=$(cut -d' ' -f1 /proc/uptime)
echo "checks took $(( ${now%.*} - ${started%.*} )) s, up ${now%.*} s" > "$out/finished"
say "done: $(grep -c '^PASS' "$checks") passed, $(grep -c '^FAIL' "$checks") failed"
