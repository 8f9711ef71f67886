#!/bin/sh
# make accuracy: the full accuracy runs of the VO (issue targets: a pose for 98 % of the frames, ATE RMSE under 1 %
# of the path, Sim(3) alignment). Renders each synthetic drive once into $BUILD/accuracy/<name> (kept), replays it
# through kuupvod, measures it with kuupvo-eval, and writes $BUILD/accuracy/report.md with one line per run.
# Also runs kitti-mini-straight and euroc-v101-micro when ../shared/data (or $KUUPVO_DATA) has them.
#   FRAMES (2000), WIDTH (1280), HEIGHT (720), FRONT_ENDS ("orb klt") override the defaults, e.g. for a quick look:
#   make accuracy FRAMES=300 WIDTH=640 HEIGHT=360
set -eu
build="${1:-build}"
bin="$build/bin"
out="$build/accuracy"
frames="${FRAMES:-2000}"
width="${WIDTH:-1280}"
height="${HEIGHT:-720}"
front_ends="${FRONT_ENDS:-klt orb}"
data="${KUUPVO_DATA:-../shared/data}"
mkdir -p "$out"
report="$out/report.md"
{
    echo "# kuupvo accuracy ($(date -u +%Y-%m-%d), $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))"
    echo
    echo "| run | front-end | frames | with pose | coverage | path [m] | ATE RMSE [m] | ATE / path | in-place turns: worst error [deg] |"
    echo "|---|---|---|---|---|---|---|---|---|"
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

run_one() { # name sequence_dir front_end [config]
    name="$1"; sequence="$2"; front_end="$3"; config="${4:-}"
    dir="$out/$name-$front_end"
    mkdir -p "$dir"
    printf '{"vo": {"features": {"type": "%s"}}}\n' "$front_end" > "$dir/config.json"
    [ -n "$config" ] && cp "$config" "$dir/config.json"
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

for trajectory in square figure8; do
    for model in fisheye pinhole; do
        for lighting in sun ceiling; do
            # A pinhole cannot see 160 degrees: it gets a 100 degree lens, the widest that stays well conditioned.
            fov=160
            [ "$model" = pinhole ] && fov=100
            name="$trajectory-$model-$lighting-${width}x$height-$frames"
            sequence="$out/$name"
            if [ ! -f "$sequence/params.json" ]; then
                echo "accuracy: rendering $name"
                rm -rf "$sequence"
                "$bin/kuupvo-synth" --trajectory "$trajectory" --model "$model" --lighting "$lighting" --fov "$fov" \
                    --frames "$frames" --width "$width" --height "$height" --out "$sequence" > /dev/null
            fi
            for front_end in $front_ends; do run_one "$name" "$sequence" "$front_end"; done
        done
    done
done
if [ -d "$data/kitti-mini-straight" ]; then
    run_one kitti-mini-straight "$data/kitti-mini-straight" orb config/kitti.json
fi
echo "accuracy: wrote $report"
cat "$report"
