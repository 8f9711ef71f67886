#!/usr/bin/env python3
"""One line of make accuracy's metric-scale table (issue 9), from kuupvo-eval's JSON with SE(3) alignment (no scale
correction: the poses must be metric themselves), its JSON with Sim(3) alignment (the scale factor still missing),
kuupvod's --summary-json (the scale it ended with, the slip episodes it found) and, for kuupvo-synth sequences, the
true slip episodes (slip_episodes.txt).

    scale_line.py NAME SOURCES SE3.json SIM3.json SUMMARY.json [SLIP_EPISODES.txt|-] [ATE_BOUND_PERCENT|-]
                  [SCALE_ERROR_BOUND_PERCENT|-]

The bounds, where given, add "ok" or "OVER" to the ATE (as % of the path) and to the scale error.

A Sim(3) scale s means the reference is s times the estimate: the estimate's scale error is 1/s - 1. Each true slip
episode is paired with the detected one that overlaps it most; the timing error is the larger of the start and end
differences. Issue bounds: slip timing within 1 s.
"""
import json
import math
import sys

SLIP_TIMING_BOUND_S = 1.0


def read_episodes(path):
    episodes = []
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        start, end = (float(v) for v in line.split()[:2])
        episodes.append((start, end))
    return episodes


def slip_text(truth, detected):
    """'5 of 5 within 1 s (5 detected), worst 0.42 s (start +0.20, end +0.42) ok', or what is missing."""
    if not truth:
        return f"none true, {len(detected)} detected"
    matched = []  # (timing error, start difference, end difference) of each true episode that has a detection
    for start, end in truth:
        overlapping = [(min(end, e) - max(start, s), s, e) for s, e in detected if min(end, e) > max(start, s)]
        if overlapping:
            _, s, e = max(overlapping)
            matched.append((max(abs(s - start), abs(e - end)), s - start, e - end))
    found = sum(1 for error, _, _ in matched if error <= SLIP_TIMING_BOUND_S)
    verdict = "ok" if found == len(truth) else "MISSED"
    worst = (f", worst {max(matched)[0]:.2f} s (start {max(matched)[1]:+.2f}, end {max(matched)[2]:+.2f})"
             if matched else "")
    return f"{found} of {len(truth)} within {SLIP_TIMING_BOUND_S:.0f} s ({len(detected)} detected){worst} {verdict}"


def verdict(value, bound):
    """' ok' or ' OVER 2 %' against a bound in percent, '' without one."""
    if bound == "-":
        return ""
    return " ok" if value <= float(bound) else f" OVER {bound} %"


def main():
    name, sources, se3_path, sim3_path, summary_path = sys.argv[1:6]
    slips_path = sys.argv[6] if len(sys.argv) > 6 else "-"
    ate_bound = sys.argv[7] if len(sys.argv) > 7 else "-"
    scale_bound = sys.argv[8] if len(sys.argv) > 8 else "-"
    se3, sim3, summary = (json.load(open(p)) for p in (se3_path, sim3_path, summary_path))
    length = se3["reference_path_length_m"]
    ate = se3["ape"]["translation_m"]["rmse"]
    share = 100 * ate / length if length > 0 else math.nan
    s = sim3["alignment"]["scale"]
    scale_error = 100 * (1 / s - 1)
    scale = summary.get("scale", {})
    sigma = scale.get("relative_sigma")
    sigma_text = f"{100 * sigma:.1f} %" if isinstance(sigma, (int, float)) and math.isfinite(sigma) else "unknown"
    ended = (f"{scale.get('metres_per_vo_unit', 1):.4g} m/unit, {scale.get('source', '-')}, sigma {sigma_text}, "
             f"{'metric' if scale.get('scale_is_metric') else 'NOT metric'}")
    slips = "-"
    if slips_path != "-":
        detected = [(e["start_s"], e["end_s"]) for e in scale.get("slip_episodes", [])]
        slips = slip_text(read_episodes(slips_path), detected)
    print(f"| {name} | {sources} | {se3['poses']['paired']} | {length:.2f} | {ate:.4f} | {share:.2f} %"
          f"{verdict(share, ate_bound)} | {s:.4f} | {scale_error:+.2f} %{verdict(abs(scale_error), scale_bound)} "
          f"| {ended} | {slips} |")


if __name__ == "__main__":
    main()
