#!/usr/bin/env python3
"""make bench's report: bench/results.md and bench/speed_accuracy.png from the runs tools/bench/run-bench.sh made.

Per combination (sequence, front-end, scale, threads) the figures are medians over the repetitions: of each run's
mean and standard deviation of ms per frame per stage, of its CPU use and of its ATE. FPS is 1000 / the mean total
ms per frame, as the thesis computed it, and also frames processed over the run's wall time.
"""
import argparse
import json
import os
import platform
import statistics
import subprocess
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STAGES = ["preprocess", "features", "matching", "motion", "total"]
SEQUENCE_TITLES = {
    "kitti": "kitti-mini-straight (51 frames, 1226x370, 60 m)",
    "synthetic": "synthetic square with four tank turns (kuupvo-synth, 1280x720 fisheye, 160 degrees)",
}
# The thesis's tables 4.1 and 4.2: FPS from detection + matching + pose estimation, per detector and scale.
THESIS_FPS = {
    "laptop": {"akaze": [21.3, 45.5, 111.1, 333.3], "sift": [13.5, 25.0, 47.6, 125.0],
               "surf": [14.7, 25.6, 47.6, 125.0], "orb": [62.5, 66.7, 90.9, 250.0], "cuda_orb": [76.9, 76.9, None, None]},
    "Jetson Orin Nano": {"sift": [4.0, 7.41, 15.2, 41.7], "surf": [4.4, 7.30, 14.0, 40.0],
                         "orb": [16.7, 20.4, 31.2, 90.9], "cuda_orb": [19.6, 22.7, None, None]},
}
THESIS_SCALES = [1.0, 0.75, 0.5, 0.25]


def median(values):
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def machine():
    model = "unknown CPU"
    for line in open("/proc/cpuinfo"):
        if line.startswith("model name"):
            model = line.split(":", 1)[1].strip()
            break
    return f"{model}, {os.cpu_count()} cores, {platform.machine()}, Linux {platform.release()}"


def opencv_version():
    try:
        out = subprocess.run(["pkg-config", "--modversion", "opencv4"], capture_output=True, text=True, check=True)
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def combine(runs):
    """The figures of one combination from its repetitions."""
    done = [r for r in runs if r["summary"] and r["summary"]["frames"] > 0]
    row = {"runs": len(runs), "completed": len(done)}
    if not done:
        row["failure"] = runs[0]["log_tail"].strip().splitlines()[-1] if runs[0]["log_tail"].strip() else "no frame processed"
        return row
    for stage in STAGES:
        row[stage] = median([r["summary"]["stage_ms"][stage]["mean"] for r in done])
        row[stage + "_std"] = median([r["summary"]["stage_ms"][stage]["stddev"] for r in done])
    row["total_median"] = median([r["summary"]["stage_ms"]["total"]["median"] for r in done])
    row["fps"] = 1000.0 / row["total"] if row["total"] else None
    row["throughput_fps"] = median([r["summary"]["loop"]["processed"] / r["summary"]["process"]["wall_s"]
                                    for r in done if r["summary"]["process"]["wall_s"] > 0])
    row["cpu_percent"] = median([r["summary"]["process"]["cpu_percent_of_one_core"] for r in done])
    row["peak_rss_mib"] = max(r["summary"]["process"]["peak_rss_bytes"] for r in done) / 2**20
    row["coverage"] = median([r["summary"]["tracking"]["with_pose"] / r["summary"]["frames"] for r in done])
    evaluated = [r for r in done if r["eval"]]
    if evaluated:
        row["ate_m"] = median([r["eval"]["ape"]["translation_m"]["rmse"] for r in evaluated])
        length = evaluated[0]["eval"]["reference_path_length_m"]
        row["ate_percent"] = 100.0 * row["ate_m"] / length if length > 0 else None
    return row


def fmt(value, digits=1, suffix=""):
    return "-" if value is None else f"{value:.{digits}f}{suffix}"


def speed_table(rows, sequence):
    lines = [
        "| front-end | scale | threads | preprocess | detection | matching | motion | total (median) | FPS | "
        "CPU [% of a core] | peak RSS [MiB] | with a pose | ATE RMSE [m] | ATE / path |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for (seq, front_end, scale, threads), row in rows:
        if seq != sequence:
            continue
        mode = "1 core" if threads == 1 else "all cores"
        if "failure" in row:
            lines.append(f"| {front_end} | {scale:g} | {mode} | no run completed: {row['failure']} |"
                         + " |" * 10)
            continue
        stages = " | ".join(f"{row[s]:.2f} ± {row[s + '_std']:.2f}" for s in STAGES[:4])
        lines.append(
            f"| {front_end} | {scale:g} | {mode} | {stages} | {row['total']:.2f} ± {row['total_std']:.2f} "
            f"({row['total_median']:.2f}) | {fmt(row['fps'])} | {fmt(row['cpu_percent'], 0)} | "
            f"{fmt(row['peak_rss_mib'], 0)} | {100 * row['coverage']:.1f} % | {fmt(row.get('ate_m'), 4)} | "
            f"{fmt(row.get('ate_percent'), 2, ' %')} |")
    return "\n".join(lines)


def threading_table(rows, sequence):
    by_key = {key: row for key, row in rows}
    lines = ["| front-end | scale | total ms, 1 core | total ms, all cores | speed-up | CPU [% of a core], all cores |",
             "|---|---|---|---|---|---|"]
    for (seq, front_end, scale, threads), single in rows:
        if seq != sequence or threads != 1 or "failure" in single:
            continue
        multi = by_key.get((seq, front_end, scale, 0))
        if not multi or "failure" in multi:
            continue
        lines.append(f"| {front_end} | {scale:g} | {single['total']:.2f} | {multi['total']:.2f} | "
                     f"{single['total'] / multi['total']:.2f}x | {fmt(multi['cpu_percent'], 0)} |")
    return "\n".join(lines) if len(lines) > 2 else ""


def thesis_table(rows):
    by_key = {key: row for key, row in rows}
    lines = ["| detector | where | " + " | ".join(f"scale {s:g}" for s in THESIS_SCALES) + " |",
             "|---|---|" + "---|" * len(THESIS_SCALES)]
    front_ends = sorted({key[1] for key, _ in rows} | set(THESIS_FPS["laptop"]))
    for front_end in front_ends:
        for where, table in THESIS_FPS.items():
            if front_end in table:
                cells = [fmt(v) for v in table[front_end]]
                lines.append(f"| {front_end} | thesis, {where} | " + " | ".join(cells) + " |")
        cells = []
        for scale in THESIS_SCALES:
            row = by_key.get(("kitti", front_end, scale, 1))
            if row and "failure" not in row:
                cells.append(fmt(1000.0 / (row["features"] + row["matching"] + row["motion"])))
            else:
                cells.append("-")
        if any(c != "-" for c in cells):
            lines.append(f"| {front_end} | kuupvo, this machine, 1 core, KITTI | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def realtime_section(folder):
    lines = ["| threads | captured | processed | dropped | overruns (budget) | latency median [ms] | latency p99 [ms] "
             "| CPU [% of a core] | with a pose | ATE RMSE [m] |", "|---|---|---|---|---|---|---|---|---|---|"]
    found = False
    for threads in (1, 0):
        path = os.path.join(folder, f"summary-t{threads}.json")
        if not os.path.exists(path):
            continue
        found = True
        s = json.load(open(path))
        ev_path = os.path.join(folder, f"eval-t{threads}.json")
        ate = json.load(open(ev_path))["ape"]["translation_m"]["rmse"] if os.path.exists(ev_path) else None
        loop = s["loop"]
        lines.append(
            f"| {'1 core' if threads == 1 else 'all cores'} | {loop['captured']} | {loop['processed']} | "
            f"{loop['dropped']} | {loop['overruns']} ({loop['budget_ms']:.0f} ms) | {s['latency_ms']['median']:.1f} | "
            f"{s['latency_ms']['p99']:.1f} | {s['process']['cpu_percent_of_one_core']:.0f} | "
            f"{100 * s['tracking']['with_pose'] / max(1, s['frames']):.1f} % | {fmt(ate, 3)} |")
    return "\n".join(lines) if found else "(no realtime run: the synthetic sequence was left out)"


def plot(rows, path):
    sequences = [s for s in SEQUENCE_TITLES if any(key[0] == s for key, _ in rows)]
    fig, axes = plt.subplots(1, max(1, len(sequences)), figsize=(7 * max(1, len(sequences)), 5.5), squeeze=False)
    markers = {"orb": "o", "sift": "s", "akaze": "^", "brisk": "D", "klt": "*", "surf": "v", "cuda_orb": "P"}
    for ax, sequence in zip(axes[0], sequences):
        for front_end in sorted({key[1] for key, _ in rows}):
            points = [(row["total"], row["ate_percent"], key[2]) for key, row in rows
                      if key[0] == sequence and key[1] == front_end and key[3] == 1 and row.get("ate_percent")]
            if not points:
                continue
            points.sort()
            ax.plot([p[0] for p in points], [p[1] for p in points], marker=markers.get(front_end, "x"),
                    label=front_end, linewidth=0.8)
            for x, y, scale in points:
                ax.annotate(f"{scale:g}", (x, y), textcoords="offset points", xytext=(4, 3), fontsize=7)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("ms per frame (mean, one core)")
        ax.set_ylabel("ATE RMSE, % of the path (Sim(3))")
        ax.set_title(SEQUENCE_TITLES[sequence], fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.suptitle("kuupvo: speed against accuracy per front-end; labels are the image scale", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def carried_sections(path, written):
    """The sections of an existing results.md that make bench does not measure itself (measured by other commands,
    each naming its own), so that a new bench keeps them: every "## " section whose title this report lacks."""
    if not os.path.exists(path):
        return []
    kept, keep = [], False
    for line in open(path).read().split("\n"):
        if line.startswith("## "):
            keep = line[3:] not in written
        if keep:
            kept.append(line)
    return kept


def main():
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", required=True, help="runs.jsonl of run-bench.sh")
    parser.add_argument("--realtime", required=True, help="the folder of the realtime runs")
    parser.add_argument("--results", required=True, help="where results.md and speed_accuracy.png go")
    parser.add_argument("--repeat", type=int, required=True)
    parser.add_argument("--finished", required=True, help="when the last run ended (UTC), for the report's head")
    parser.add_argument("--load", required=True, help="/proc/loadavg's first three figures then")
    args = parser.parse_args()

    groups = {}
    for line in open(args.runs):
        run = json.loads(line)
        key = (run["sequence"], run["front_end"], run["scale"], run["threads"])
        groups.setdefault(key, []).append(run)
    order = {"orb": 0, "sift": 1, "akaze": 2, "brisk": 3, "klt": 4, "surf": 5, "cuda_orb": 6}
    keys = sorted(groups, key=lambda k: (k[0], order.get(k[1], 9), -k[2], -k[3]))
    rows = [(key, combine(groups[key])) for key in keys]

    os.makedirs(args.results, exist_ok=True)
    out = [
        "# kuupvo bench (make bench)",
        "",
        f"Runs ended {args.finished} on {machine()}; OpenCV {opencv_version()}; load average then {args.load}.",
        "",
        f"Method: every combination replayed {args.repeat} times at fast pace (every frame, each as soon as the last "
        "is done) after one warm-up run per sequence; the figures are the medians over the repetitions. Times are "
        "kuupvod's own per-frame stage times (mean ± standard deviation over the frames, ms). 1 core: loop.threads 1, "
        "the VO single-threaded, while the capture thread decodes the next image (replay only: a camera's frames "
        "need no decoding) on another core; all cores: OpenCV's parallel loops on every core, run at the larger "
        "scales only (THREADED_SCALES). The realtime runs with 1 core pin all of kuupvod to CPU 0. FPS = 1000 / mean total ms. CPU is the process's CPU time over its wall "
        "time, all threads. ATE RMSE after Sim(3) alignment (kuupvo-eval), on the same runs, of the VO's own trajectory "
        "(vo.scale off; the realtime runs below keep the default metric scale).",
        "",
    ]
    for sequence, title in SEQUENCE_TITLES.items():
        if not any(key[0] == sequence for key, _ in rows):
            continue
        out += [f"## {title}", "", speed_table(rows, sequence), ""]
        threading = threading_table(rows, sequence)
        if threading:
            out += ["Threading gain:", "", threading, ""]
    out += ["## The daemon at realtime pace (20 FPS synthetic drive, default config, LCM on)", "",
            "Latency is from the frame's entry into the frame ring (when the replay releases it, as a camera would "
            "deliver it) to the return of its pose's LCM publish.", "", realtime_section(args.realtime), ""]
    out += ["## Against the thesis (tables 4.1 and 4.2)", "",
            "FPS from detection + matching + pose estimation only, as the thesis computed it; the thesis ran its own "
            "sequence on a laptop and a Jetson Orin Nano, kuupvo runs kitti-mini-straight here.", "",
            thesis_table(rows), ""]
    out += ["![speed against accuracy](speed_accuracy.png)", ""]
    results = os.path.join(args.results, "results.md")
    out += carried_sections(results, {line[3:] for line in out if line.startswith("## ")})
    open(results, "w").write("\n".join(out))
    plot(rows, os.path.join(args.results, "speed_accuracy.png"))


if __name__ == "__main__":
    main()
