#!/usr/bin/env python3
"""KITTI ORB over nearby settings: how far one kitti-mini-straight figure stands for the configuration.

usage: kitti_sensitivity.py BIN_DIR SEQUENCE_DIR CONFIG OUT_DIR

Runs the sequence through kuupvod with CONFIG (the VO's own trajectory: vo.scale off, one VO thread, as the
pipeline test runs it) and again with each of a few settings moved by a small step, one at a time, and measures each
run with kuupvo-eval (Sim(3)); then each setting once more with the metric scale from the camera height (vo.scale on),
whose error is 1 / (the Sim(3) scale) - 1, as the pipeline's camera-height test measures it. ORB's trajectory on these 51 frames follows round-off: a change that moves no pose by a
micrometre at first can move the ATE from 0.05 to 0.3 m once a discrete decision (a keyframe, an inlier) goes the
other way. So a code change is judged by the median and the share within the test's bounds over all of these runs,
not by the one run the test makes. Writes OUT_DIR/kitti-sensitivity.md (one row per run, then the summary line) and
prints it.
"""
import concurrent.futures
import copy
import json
import os
import statistics
import subprocess
import sys

# The tests' bounds (test/vo/pipeline_test.cpp): a pose for 50 of the 51 frames, ATE RMSE at most 0.10 m; the
# camera height's scale error at most 5 %.
MIN_POSES = 50
MAX_ATE_M = 0.10
MAX_SCALE_ERROR = 0.05

# (dotted key, steps added to the configured value); each step makes one run.
NEARBY = [
    ("vo.matching.guided.window_px", [-6.0, -4.0, -2.0, 2.0, 4.0, 6.0]),
    ("vo.features.max_features", [-100, -50, 50, 100]),
    ("vo.ba.huber_px", [-0.1, 0.1]),
    ("vo.motion.pnp.ransac_threshold_px", [-0.2, 0.2]),
    ("vo.ba.window_keyframes", [-1, 1]),
    ("vo.features.orb.fast_threshold", [-2, 2]),
]


def lookup(config, key):
    node = config
    for part in key.split("."):
        node = node[part]
    return node


def assign(config, key, value):
    parts = key.split(".")
    node = config
    for part in parts[:-1]:
        node = node.setdefault(part, {})
    node[parts[-1]] = value


def run(binary_dir, sequence, out_dir, name, config):
    folder = os.path.join(out_dir, name)
    os.makedirs(folder, exist_ok=True)
    config_file = os.path.join(folder, "config.json")
    with open(config_file, "w") as f:
        json.dump(config, f, indent=2)
    estimate = os.path.join(folder, "estimate.tum")
    summary = os.path.join(folder, "summary.json")
    replay = subprocess.run([os.path.join(binary_dir, "kuupvod"), "--config", config_file, "--replay", sequence,
                             "--no-progress", "--trajectory", estimate, "--summary-json", summary],
                            capture_output=True, text=True)
    if replay.returncode != 0:
        return {"name": name, "error": "kuupvod exit status %d: %s" % (replay.returncode, replay.stderr[-300:])}
    evaluation = os.path.join(folder, "eval.json")
    evaluated = subprocess.run([os.path.join(binary_dir, "kuupvo-eval"), "--ref",
                                os.path.join(sequence, "groundtruth.tum"), "--est", estimate, "--format", "tum",
                                "--align", "sim3", "--json", evaluation], capture_output=True, text=True)
    if evaluated.returncode != 0:
        return {"name": name, "error": "kuupvo-eval: " + (evaluated.stderr or evaluated.stdout)[-300:]}
    with open(evaluation) as f:
        report = json.load(f)
    with open(summary) as f:
        totals = json.load(f)
    return {"name": name, "poses": report["poses"]["paired"], "ate_m": report["ape"]["translation_m"]["rmse"],
            "keyframes": totals["tracking"]["keyframes"], "scale_error": 1.0 / report["alignment"]["scale"] - 1.0}


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__.strip().splitlines()[2])
    binary_dir, sequence, config_path, out_dir = sys.argv[1:5]
    for needed in (os.path.join(binary_dir, "kuupvod"), os.path.join(binary_dir, "kuupvo-eval"),
                   os.path.join(sequence, "groundtruth.tum"), config_path):
        if not os.path.isfile(needed):
            sys.exit("kitti_sensitivity: %s is missing (build with make; the sequence needs its groundtruth.tum)"
                     % needed)
    printed = subprocess.run([os.path.join(binary_dir, "kuupvod"), "--config", config_path, "--print-config"],
                             capture_output=True, text=True)
    if printed.returncode != 0:
        sys.exit("kitti_sensitivity: kuupvod --print-config failed: " + printed.stderr.strip())
    base = json.loads(printed.stdout)
    assign(base, "vo.scale.enabled", False)
    assign(base, "loop.threads", 1)
    assign(base, "lcm.enabled", False)

    runs = [("as configured", "-", base)]
    for key, steps in NEARBY:
        value = lookup(base, key)
        for step in steps:
            moved = copy.deepcopy(base)
            assign(moved, key, type(value)(value + step))
            runs.append(("%s %s" % (key, lookup(moved, key)), "%+g" % step, moved))
    jobs = []
    for index, (_, _, config) in enumerate(runs):
        metric = copy.deepcopy(config)
        assign(metric, "vo.scale.enabled", True)
        jobs += [("run-%02d" % index, config), ("run-%02d-metric" % index, metric)]
    # Each run its own frame ring, so that runs side by side (and a kuupvod service) do not meet.
    for index, (_, config) in enumerate(jobs):
        assign(config, "frame_ring.name", "/kuupvo-sensitivity-%d-%d" % (os.getpid(), index))

    os.makedirs(out_dir, exist_ok=True)
    with concurrent.futures.ThreadPoolExecutor(max(1, os.cpu_count() or 1)) as pool:
        finished = list(pool.map(lambda job: run(binary_dir, sequence, out_dir, job[0], job[1]), jobs))
    results, metric_results = finished[0::2], finished[1::2]

    lines = ["| setting | step | poses | ATE RMSE [m] | keyframes | within the test's bounds | camera-height scale "
             "error | within 5 % |", "|---|---|---|---|---|---|---|---|"]
    ates, within, scale_errors, scale_within = [], 0, [], 0
    for (label, step, _), result, metric in zip(runs, results, metric_results):
        if "error" in metric:
            scale_cells = "%s | no" % metric["error"].replace("|", "/")
        else:
            scale_ok = abs(metric["scale_error"]) <= MAX_SCALE_ERROR
            scale_within += scale_ok
            scale_errors.append(metric["scale_error"])
            scale_cells = "%+.2f %% | %s" % (100 * metric["scale_error"], "yes" if scale_ok else "no")
        if "error" in result:
            lines.append("| %s | %s | - | %s | - | no | %s |" % (label, step, result["error"].replace("|", "/"),
                                                                scale_cells))
            continue
        ok = result["poses"] >= MIN_POSES and result["ate_m"] <= MAX_ATE_M
        within += ok
        # A run that lost its poses counts as failed at any ATE: its median entry is infinite.
        ates.append(result["ate_m"] if result["poses"] >= MIN_POSES else float("inf"))
        lines.append("| %s | %s | %d | %.4f | %d | %s | %s |" % (label, step, result["poses"], result["ate_m"],
                                                                result["keyframes"], "yes" if ok else "no",
                                                                scale_cells))
    median = statistics.median(ates) if ates else float("inf")
    lines.append("")
    lines.append("kitti-mini-straight, ORB, %s and %d nearby settings: median ATE RMSE %s, %d of %d within the "
                 "test's bounds (%d poses, %.2f m); camera-height scale: median error %s, %d of %d within %.0f %%"
                 % (os.path.basename(config_path), len(runs) - 1,
                    "%.4f m" % median if median != float("inf") else "-", within, len(runs), MIN_POSES, MAX_ATE_M,
                    "%+.2f %%" % (100 * statistics.median(scale_errors)) if scale_errors else "-", scale_within,
                    len(runs), 100 * MAX_SCALE_ERROR))
    text = "\n".join(lines) + "\n"
    with open(os.path.join(out_dir, "kitti-sensitivity.md"), "w") as f:
        f.write(text)
    sys.stdout.write(text)


if __name__ == "__main__":
    main()
