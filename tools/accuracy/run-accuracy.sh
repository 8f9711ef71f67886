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
front_ends="${FRONT_ENDS:-orb klt}"
data="${KUUPVO_DATA:-../shared/data}"
mkdir -p "$out"
report="$out/report.md"
{
    echo "# kuupvo accuracy ($(date -u +%Y-%m-%d), $(uname -m), $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'))"
    echo
    echo "| run | front-end | frames | with pose | coverage | path [m] | ATE RMSE [m] | ATE / path |"
    echo "|---|---|---|---|---|---|---|---|"
} > "$report"

# One line of the report from kuupvo-eval's JSON.
report_line() { # name front_end eval.json frames
    /usr/bin/python3 - "$@" >> "$report" <<'PY'
import json, sys
name, front_end, path, frames = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
r = json.load(open(path))
length = r["reference_path_length_m"]
ate = r["ape"]["translation_m"]["rmse"]
ratio = f"{100 * ate / length:.2f} %" if length > 0 else "-"
print(f"| {name} | {front_end} | {frames} | {r['poses']['paired']} | {100 * r['coverage']:.1f} % | {length:.2f} | {ate:.4f} | {ratio} |")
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
        report_line "$name" "$front_end" "$dir/eval.json" "$(grep -c . "$sequence/times.txt")"
    else
        echo "| $name | $front_end | - | - | - | - | no evaluation: $(tail -1 "$dir/eval.txt") | - |" >> "$report"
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
