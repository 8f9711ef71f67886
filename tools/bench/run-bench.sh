#!/bin/sh
# make bench: the thesis's performance study (its tables 4.1/4.2 and D.1/D.2), reproduced with accuracy beside speed.
# For each front-end, image scale and threading mode it replays a sequence through kuupvod at fast pace, several
# times, and keeps kuupvod's --summary-json (ms per stage, CPU, peak RSS) and kuupvo-eval's ATE (Sim(3)) of the same
# run. Then it runs kuupvod at realtime pace on the 20 FPS synthetic drive for dropped frames, overruns and latency.
# tools/bench/realtime-run.sh makes each realtime run; tools/bench/bench_report.py turns it all into bench/results.md and bench/speed_accuracy.png.
#
#   REPEAT (3)              timed runs per combination, after one warm-up run per sequence that is not counted
#   FRONT_ENDS              default: orb sift akaze brisk klt, plus surf and cuda_orb when the build has them
#   SCALES ("1 0.75 0.5 0.25")  image scale = 1 / vo.preprocess.downscale
#   SEQUENCES ("kitti synthetic")  kitti-mini-straight (from ../shared/data or $KUUPVO_DATA) and a 1280x720 fisheye
#                           square drive with four tank turns (kuupvo-synth, rendered once into $BUILD/bench)
#   FRAMES (280)            frames of the synthetic drive (280 close the square)
#   THREADS ("1 0")         loop.threads per mode: 1 = the VO single-threaded (one core's work), 0 = every core.
#                           At fast pace neither is pinned: the capture thread decodes the next PNG meanwhile, work
#                           a camera's frames do not need, and pinned to the VO's core it ran inside the VO's stage
#                           times (docs/decisions.md, "make bench: method").
#                           The realtime runs with 1 are pinned to CPU 0 (taskset): the daemon on one core.
#   THREADED_SCALES ("1 0.5")  the scales that also run in the modes other than 1 (the gain of threads shows
#                           at the large scales; the small ones would only double the bench's time)
#   RESULTS (bench)         where results.md and the plot go
#   WORK ($BUILD/bench)     where the rendered sequence and every run's files go
set -eu
build="${1:-build}"
bin="$build/bin"
out="${WORK:-$build/bench}"
data="${KUUPVO_DATA:-../shared/data}"
repeat="${REPEAT:-3}"
scales="${SCALES:-1 0.75 0.5 0.25}"
sequences="${SEQUENCES:-kitti synthetic}"
frames="${FRAMES:-280}"
thread_modes="${THREADS:-1 0}"
threaded_scales="${THREADED_SCALES:-1 0.5}"
results="${RESULTS:-bench}"
features="$build/generated/kuupvo/build_features.hpp"

if [ -z "${FRONT_ENDS:-}" ]; then
    FRONT_ENDS="orb sift akaze brisk klt"
    grep -q 'KUUPVO_HAVE_XFEATURES2D 1' "$features" && FRONT_ENDS="$FRONT_ENDS surf"
    grep -q 'KUUPVO_HAVE_OPENCV_CUDA 1' "$features" && FRONT_ENDS="$FRONT_ENDS cuda_orb"
fi
command -v taskset > /dev/null ||
    { echo "bench: taskset (util-linux) is needed for the single-core realtime runs" >&2; exit 1; }
mkdir -p "$out/runs" "$results"
runs="$out/runs.jsonl"
: > "$runs"

synthetic="$out/square-fisheye-1280x720-$frames"
if echo "$sequences" | grep -q synthetic && [ ! -f "$synthetic/params.json" ]; then
    echo "bench: rendering the synthetic drive (1280x720 fisheye, square with four tank turns, $frames frames)"
    rm -rf "$synthetic"
    # Sides of 0.4 m at 0.2 m/s and turns at 60 deg/s: 40 frames a side, 30 a turn, so 280 frames close the square.
    "$bin/kuupvo-synth" --trajectory square --set trajectory.side_m=0.4 --set trajectory.turn_rate_deg_s=60 \
        --frames "$frames" --width 1280 --height 720 --out "$synthetic" > /dev/null
fi

sequence_dir() { # name
    case "$1" in
        kitti) echo "$data/kitti-mini-straight" ;;
        synthetic) echo "$synthetic" ;;
    esac
}

# The config of one run: the sequence's base config with the front-end, scale and thread count set, LCM off and a
# frame ring of its own (a kuupvod running beside the bench, such as the service, keeps the default one), and no
# metric scale. KITTI's
# base is config/kitti.json (ORB with keyframe matching); KLT follows tracks, so it runs in feature_tracks mode there,
# and on the images as they are: KITTI's are rectified, so the config's undistortion only resamples them to a centred
# principal point, which ORB's result on this clip happens to favour and KLT, on the camera's own model, does
# better without. KLT also keeps 1000 tracks instead of 1500: KITTI's frames have half the pixels of the rover's
# 1280x720, so 1000 there are still denser than the rover's 1500, and the flow's work goes with the track count.
# The measurements behind both: docs/decisions.md, "make bench: method".
write_config() { # sequence front_end scale threads file
    /usr/bin/python3 - "$@" "/kuupvo-bench-$$" <<'PY'
import json, sys
sequence, front_end, scale, threads, path, ring = sys.argv[1:7]
config = json.load(open("config/kitti.json")) if sequence == "kitti" else {}
vo = config.setdefault("vo", {})
vo.setdefault("features", {})["type"] = front_end
vo.setdefault("preprocess", {})["downscale"] = 1.0 / float(scale)
if front_end == "klt":
    vo.setdefault("tracking", {})["mode"] = "feature_tracks"
    vo.setdefault("preprocess", {})["undistort"] = False
    if sequence == "kitti":
        vo["features"]["max_features"] = 1000
# The VO's own trajectory: the metric scale, fitted online, would fold its own error into the front-ends' ATE.
vo.setdefault("scale", {})["enabled"] = False
config.setdefault("loop", {})["threads"] = int(threads)
config["lcm"] = {"enabled": False}
config["frame_ring"] = {"name": ring}
json.dump(config, open(path, "w"), indent=2)
PY
}

# One replay: kuupvod's summary JSON and the ATE of its trajectory, as one line of $record (runs.jsonl).
run_one() { # sequence front_end scale threads repetition
    sequence="$1"; front_end="$2"; scale="$3"; threads="$4"; repetition="$5"
    dir="$out/runs/$sequence-$front_end-$scale-t$threads-$repetition"
    mkdir -p "$dir"
    write_config "$sequence" "$front_end" "$scale" "$threads" "$dir/config.json"
    status=0
    "$bin/kuupvod" --config "$dir/config.json" --replay "$(sequence_dir "$sequence")" --no-progress \
        --trajectory "$dir/estimate.tum" --summary-json "$dir/summary.json" > "$dir/summary.txt" 2> "$dir/log.txt" \
        || status=$?
    reference="$(sequence_dir "$sequence")/groundtruth.txt"
    [ -f "$reference" ] || reference="$(sequence_dir "$sequence")/groundtruth.tum"
    if [ $status -ne 0 ] || [ ! -f "$dir/estimate.tum" ] ||
            ! "$bin/kuupvo-eval" --ref "$reference" --est "$dir/estimate.tum" --format tum --align sim3 \
                --json "$dir/eval.json" > "$dir/eval.txt" 2>&1; then
        rm -f "$dir/eval.json"
    fi
    /usr/bin/python3 - "$sequence" "$front_end" "$scale" "$threads" "$repetition" "$dir" "$status" >> "$record" <<'PY'
import json, os, sys
sequence, front_end, scale, threads, repetition, folder, status = sys.argv[1:8]
def load(name):
    path = os.path.join(folder, name)
    return json.load(open(path)) if os.path.exists(path) else None
print(json.dumps({"sequence": sequence, "front_end": front_end, "scale": float(scale), "threads": int(threads),
                  "repetition": repetition, "exit_status": int(status), "summary": load("summary.json"),
                  "eval": load("eval.json"), "log_tail": open(os.path.join(folder, "log.txt")).read()[-400:]}))
PY
}

for sequence in $sequences; do
    if [ ! -d "$(sequence_dir "$sequence")" ]; then
        echo "bench: $(sequence_dir "$sequence") is missing: $sequence is left out"
        continue
    fi
    echo "bench: $sequence: warm-up run (not counted)"
    record=/dev/null
    run_one "$sequence" klt 1 0 warmup
    record="$runs"
    for repetition in $(seq 1 "$repeat"); do
        for front_end in $FRONT_ENDS; do
            for scale in $scales; do
                for threads in $thread_modes; do
                    if [ "$threads" != 1 ] && ! echo " $threaded_scales " | grep -q " $scale "; then continue; fi
                    echo "bench: $sequence, $front_end, scale $scale, loop.threads $threads, run $repetition of $repeat"
                    run_one "$sequence" "$front_end" "$scale" "$threads" "$repetition"
                done
            done
        done
    done
done

# The daemon as on the rover: the 20 FPS drive at realtime pace with the default config, LCM on (in a private
# network namespace when this host has no route for LCM's multicast group, else LCM's in-process memq provider).
realtime="$out/realtime"
mkdir -p "$realtime"
if echo "$sequences" | grep -q synthetic; then
    url="udpm://239.255.76.67:7667?ttl=0"
    in_namespace=""
    if ! ip route get 239.255.76.67 > /dev/null 2>&1; then
        if unshare -n true 2> /dev/null; then
            in_namespace="unshare -n tools/bench/realtime-run.sh --in-network-namespace"
        else
            url="memq://"
        fi
    fi
    for threads in $thread_modes; do
        echo "bench: realtime pace, loop.threads $threads, LCM at $url${in_namespace:+ (private network namespace)}"
        $in_namespace tools/bench/realtime-run.sh "$bin" "$synthetic" "$realtime" "$threads" "$url"
    done
fi

/usr/bin/python3 tools/bench/bench_report.py --runs "$runs" --realtime "$realtime" --results "$results" \
    --repeat "$repeat" --finished "$(date -u '+%Y-%m-%d %H:%M UTC')" --load "$(cut -d' ' -f1-3 /proc/loadavg)"
echo "bench: wrote $results/results.md and $results/speed_accuracy.png"
