#!/bin/sh
# make accuracy: the full accuracy runs of the VO (issue targets: a pose for 98 % of the frames, ATE RMSE under 1 %
# of the path, Sim(3) alignment). Renders each synthetic drive once into $BUILD/accuracy/<name> (kept), replays it
# through kuupvod, measures it with kuupvo-eval, and writes $BUILD/accuracy/report.md with one line per run.
# Also runs every KITTI clip of ../shared/data (or $KUUPVO_DATA) with ORB and with KLT (config/kitti.json, only
# vo.features.type changed).
# Then the metric scale (issue 9): the fisheye sun drives replayed with wheels and camera height, and with the camera
# height alone (wheel_odometry.source none), measured with SE(3) alignment only (bounds: ATE 2 % and 4 % of the path),
# the Sim(3) scale factor that would still be missing, and the slip episodes found against kuupvo-synth's truth
# (within 1 s); each KITTI clip's metric trajectory from the camera height with ORB and KLT (SE(3): ATE within
# 1.5 % and 1 % of the path; scale error within 3 %).
# Then kitti-mini-straight with ORB (config/kitti.json) over nearby settings (kitti_sensitivity.py): the median ATE and
# the camera height's scale error, and how many of those runs stay within the pipeline tests' bounds, as one run
# follows round-off there.
#   FRAMES (2000), WIDTH (1280), HEIGHT (720), FRONT_ENDS ("orb klt") override the defaults, PARTS ("vo scale
#   sensitivity")
#   picks the tables, e.g. for a quick look at the scale alone:
#   make accuracy FRAMES=300 WIDTH=640 HEIGHT=360 PARTS=scale
#   SEEDS ("1") renders the VO's drives on each of these terrains (kuupvo-synth --seed): a short run on one terrain
#   moves by about 30 % with any harmless change, so compare short runs over several, e.g. SEEDS="1 2 3".
set -eu
build="${1:-build}"
bin="$build/bin"
out="$build/accuracy"
frames="${FRAMES:-2000}"
seeds="${SEEDS:-1}"
width="${WIDTH:-1280}"
height="${HEIGHT:-720}"
front_ends="${FRONT_ENDS:-klt orb}"
parts="${PARTS:-vo scale sensitivity}"
# The issue's wheel odometry: 5 % noise per frame (kuupvo-synth's default 2 % encoder bias and 10 % of the time in
# slip episodes stay). It changes only wheel_odometry.txt; a sequence rendered without it is rendered again.
wheel_noise=0.05
here="$(dirname "$0")"
data="${KUUPVO_DATA:-../shared/data}"
mkdir -p "$out"
report="$out/report.md"
{
    echo "# kuupvo accuracy ($(date -u +%Y-%m-%d), $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))"
} > "$report"

# One line of the report from kuupvo-eval's JSON, with the in-place turns measured on the TUM files: runs of
# frames whose true rotation exceeds 0.5 degrees per frame while the rover's centre stays (square drives), and for
# each the angle between the true and the estimated rotation over the run.
report_line() { # name front_end eval.json frames reference.tum estimate.tum
    /usr/bin/python3 - "$@" >> "$report" <<'PY'
import json, sys
import numpy as np

def read_tum(path):
    poses = {}
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        v = [float(x) for x in line.split()]
        poses[round(v[0], 6)] = (np.array(v[1:4]), np.array(v[4:8]))
    return poses

def rotation(q):
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])

def angle_deg(R):
    return np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1)))

name, front_end, path, frames, ref_file, est_file = sys.argv[1:7]
r = json.load(open(path))
length = r["reference_path_length_m"]
ate = r["ape"]["translation_m"]["rmse"]
ratio = f"{100 * ate / length:.2f} %" if length > 0 else "-"
turns = "-"
if "square" in name:
    ref, est = read_tum(ref_file), read_tum(est_file)
    stamps = sorted(ref)
    R = [rotation(ref[t][1]) for t in stamps]
    turning = [False] + [angle_deg(R[k - 1].T @ R[k]) > 0.5 for k in range(1, len(R))]
    errors, k = [], 1
    while k < len(stamps):
        if not turning[k]:
            k += 1
            continue
        start = k - 1
        while k < len(stamps) and turning[k]:
            k += 1
        end = k - 1
        a, b = est.get(stamps[start]), est.get(stamps[end])
        if a is None or b is None:
            errors.append(180.0)
            continue
        truth = R[start].T @ R[end]
        estimate = rotation(a[1]).T @ rotation(b[1])
        errors.append(angle_deg(truth.T @ estimate))
    turns = f"{len(errors)} turns, worst {max(errors):.2f}" if errors else "none"
print(f"| {name} | {front_end} | {frames} | {r['poses']['paired']} | {100 * r['coverage']:.1f} % | {length:.2f} "
      f"| {ate:.4f} | {ratio} | {turns} |")
PY
}

# The config of one run, printed: FILE, or without one the JSON text DEFAULT, with the top-level blocks of OVERRIDE
# replacing its own; offline: no LCM, and a frame ring of its own, so that a kuupvod running beside it (the service)
# does not get in the way.
offline_config() { # file default override
    /usr/bin/python3 - "$1" "$2" "$3" "/kuupvo-accuracy-$$" <<'PY'
import json, sys
file, default, override, ring = sys.argv[1:5]
def merged(base, extra):
    for key, value in extra.items():
        base[key] = merged(base.get(key, {}), value) if isinstance(value, dict) else value
    return base
config = json.load(open(file)) if file else json.loads(default)
merged(config, json.loads(override))
config.setdefault("lcm", {})["enabled"] = False
config.setdefault("frame_ring", {})["name"] = ring
print(json.dumps(config, indent=2))
PY
}

# The front-end over the config's (or the defaults'), as a user switches it: vo.features.type, and feature tracks
# for KLT, which cannot match descriptors against a keyframe.
front_end_override() {
    mode=""
    [ "$1" = klt ] && mode=", \"tracking\": {\"mode\": \"feature_tracks\"}"
    echo "{\"vo\": {\"features\": {\"type\": \"$1\"}$mode}}"
}

# The KITTI clips of the data folder (each a KITTI odometry layout with its ground truth), one path per line.
kitti_clips() { for clip in "$data"/kitti-*; do [ -f "$clip/calib.txt" ] && echo "$clip"; done; true; }

run_one() { # name sequence_dir front_end [config [override]]
    name="$1"; sequence="$2"; front_end="$3"; config="${4:-}"; override="${5:-{\}}"
    dir="$out/$name-$front_end"
    mkdir -p "$dir"
    offline_config "$config" '{}' "$(front_end_override "$front_end")" > "$dir/config.json"
    offline_config "$dir/config.json" '{}' "$override" > "$dir/config.json.tmp"
    mv "$dir/config.json.tmp" "$dir/config.json"
    echo "accuracy: $name with $front_end"
    "$bin/kuupvod" --config "$dir/config.json" --replay "$sequence" --no-progress --trajectory "$dir/estimate.tum" \
        > "$dir/summary.txt"
    reference="$sequence/groundtruth.txt"
    [ -f "$reference" ] || reference="$sequence/groundtruth.tum"
    if "$bin/kuupvo-eval" --ref "$reference" --est "$dir/estimate.tum" --format tum --align sim3 \
            --json "$dir/eval.json" > "$dir/eval.txt" 2>&1; then
        report_line "$name" "$front_end" "$dir/eval.json" "$(grep -c . "$sequence/times.txt")" "$reference" \
            "$dir/estimate.tum"
    else
        echo "| $name | $front_end | - | - | - | - | no evaluation: $(tail -1 "$dir/eval.txt") | - | - |" >> "$report"
    fi
}

render() { # trajectory model lighting [seed]: renders the sequence once, prints its folder
    trajectory="$1"; model="$2"; lighting="$3"; seed="${4:-1}"
    # A pinhole cannot see 160 degrees: it gets a 100 degree lens, the widest that stays well conditioned.
    fov=160
    [ "$model" = pinhole ] && fov=100
    sequence="$out/$trajectory-$model-$lighting-${width}x$height-$frames"
    # Seed 1 keeps the name it always had, so that earlier renders are reused.
    [ "$seed" = 1 ] || sequence="$sequence-seed$seed"
    if ! grep -q "\"slip_sigma\": $wheel_noise" "$sequence/params.json" 2> /dev/null; then
        echo "accuracy: rendering $(basename "$sequence")" >&2
        rm -rf "$sequence"
        "$bin/kuupvo-synth" --trajectory "$trajectory" --model "$model" --lighting "$lighting" --fov "$fov" \
            --frames "$frames" --width "$width" --height "$height" --set "wheel_odometry.slip_sigma=$wheel_noise" \
            --seed "$seed" --out "$sequence" > /dev/null
    fi
    echo "$sequence"
}

# One line of the scale table: the sequence replayed with the config (or the defaults) and, for "height", the wheel
# data left out; SE(3) and Sim(3) evaluations; the true slip episodes when the sequence has them.
run_scale() { # name sequence wheels|height se3_bound_percent|- scale_bound_percent|- [config [front_end]]
    name="$1"; sequence="$2"; sources="$3"; ate_bound="$4"; scale_bound="$5"; config="${6:-}"; front_end="${7:-}"
    dir="$out/scale-$name-$sources${front_end:+-$front_end}"
    mkdir -p "$dir"
    override='{}'
    [ -n "$front_end" ] && override="$(front_end_override "$front_end")"
    offline_config "$config" '{}' "$override" > "$dir/config.json"
    if [ "$sources" = height ]; then
        offline_config "$dir/config.json" '{}' '{"wheel_odometry": {"source": "none"}}' > "$dir/config.json.tmp"
        mv "$dir/config.json.tmp" "$dir/config.json"
    fi
    echo "accuracy: scale, $name, $sources"
    "$bin/kuupvod" --config "$dir/config.json" --replay "$sequence" --no-progress --trajectory "$dir/estimate.tum" \
        --summary-json "$dir/summary.json" > "$dir/summary.txt" 2> "$dir/log.txt"
    reference="$sequence/groundtruth.txt"
    [ -f "$reference" ] || reference="$sequence/groundtruth.tum"
    slips="$sequence/slip_episodes.txt"
    [ "$sources" = wheels ] && [ -f "$slips" ] || slips=-
    label="wheels + camera height"
    [ "$sources" = height ] && label="camera height${front_end:+ ($front_end)}"
    for align in se3 sim3; do
        if ! "$bin/kuupvo-eval" --ref "$reference" --est "$dir/estimate.tum" --format tum --align "$align" \
                --json "$dir/eval-$align.json" > "$dir/eval-$align.txt" 2>&1; then
            echo "| $name | $label | no evaluation: $(tail -1 "$dir/eval-$align.txt") | | | | | | | |" >> "$scale_report"
            return
        fi
    done
    /usr/bin/python3 "$here/scale_line.py" "$name" "$label" "$dir/eval-se3.json" "$dir/eval-sim3.json" \
        "$dir/summary.json" "$slips" "$ate_bound" "$scale_bound" >> "$scale_report"
}

case " $parts " in *" vo "*)
    {
        echo
        echo "| run | front-end | frames | with pose | coverage | path [m] | ATE RMSE [m] | ATE / path | in-place turns: worst error [deg] |"
        echo "|---|---|---|---|---|---|---|---|---|"
    } >> "$report"
    for seed in $seeds; do
        for trajectory in square figure8; do
            for model in fisheye pinhole; do
                for lighting in sun ceiling; do
                    sequence="$(render "$trajectory" "$model" "$lighting" "$seed")"
                    for front_end in $front_ends; do run_one "$(basename "$sequence")" "$sequence" "$front_end"; done
                done
            done
        done
    done
    for clip in $(kitti_clips); do
        # The VO's own trajectory: config/kitti.json's metric scale is the scale table's.
        for front_end in orb klt; do
            run_one "$(basename "$clip")" "$clip" "$front_end" config/kitti.json '{"vo": {"scale": {"enabled": false}}}'
        done
    done
esac

case " $parts " in *" scale "*)
    scale_report="$out/scale-report.md"
    {
        echo
        echo "Metric scale: SE(3) alignment only (bounds: wheels + height 2 %, height alone 4 % of the path); the Sim(3)"
        echo "scale factor still missing (reference = s x estimate, scale error 1/s - 1, KITTI bound 5 %); slip"
        echo "episodes against kuupvo-synth's truth (bound 1 s)."
        echo
        echo "| run | scale from | poses | path [m] | ATE RMSE [m] | ATE / path | Sim(3) s | scale error | scale at the end | slip episodes |"
        echo "|---|---|---|---|---|---|---|---|---|---|"
    } > "$scale_report"
    for trajectory in square figure8; do
        sequence="$(render "$trajectory" fisheye sun)"
        run_scale "$(basename "$sequence")" "$sequence" wheels 2 -
        run_scale "$(basename "$sequence")" "$sequence" height 4 -
    done
    # The issue's bounds for KITTI's metric trajectory: ATE within 1 % of the path with KLT, 1.5 % with ORB.
    for clip in $(kitti_clips); do
        run_scale "$(basename "$clip")" "$clip" height 1.5 3 config/kitti.json orb
        run_scale "$(basename "$clip")" "$clip" height 1 3 config/kitti.json klt
    done
    cat "$scale_report" >> "$report"
esac

case " $parts " in *" sensitivity "*)
    if [ -d "$data/kitti-mini-straight" ]; then
        echo "accuracy: kitti-mini-straight with ORB over nearby settings"
        { echo; /usr/bin/python3 "$here/kitti_sensitivity.py" "$bin" "$data/kitti-mini-straight" config/kitti.json \
            "$out/kitti-sensitivity"; } >> "$report"
    fi
esac
echo "accuracy: wrote $report"
cat "$report"
