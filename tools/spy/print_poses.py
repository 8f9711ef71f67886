#!/usr/bin/env python3
"""Prints the poses kuupvod publishes on VO_POSE (kuupvo.pose_t), one line each, and its VO_STATUS (kuupvo.status_t)
with the metric scale and wheel slip; an example LCM consumer.

Needs the LCM Python module: Debian 12 has no python3-lcm package, but the PyPI package works:
    pip install lcm
and the generated kuupvo types, found by `make` in build/share/python (or set PYTHONPATH to the folder holding kuupvo/).

    tools/spy/print_poses.py [--channel VO_POSE] [--status-channel VO_STATUS] [--lcm-url URL]
    # URL default: $LCM_DEFAULT_URL, else LCM's own; --status-channel "": poses only
"""
import argparse
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
# The source tree's build output, or the copy `make install` puts beside this script (PREFIX/share/kuupvo/python).
for candidate in (os.path.join(HERE, "..", "..", "build", "share", "python"), os.path.join(HERE, "python")):
    if os.path.isdir(os.path.join(candidate, "kuupvo")):
        sys.path.insert(0, candidate)
        break

try:
    import lcm
except ImportError:
    sys.exit("print_poses.py: the lcm module is missing (Debian 12: pip install lcm)")
try:
    from kuupvo import pose_t, status_t
except ImportError:
    sys.exit("print_poses.py: the generated kuupvo types are missing: run 'make' or set PYTHONPATH")

STATES = {pose_t.STATE_INITIALISING: "initialising", pose_t.STATE_TRACKING: "tracking", pose_t.STATE_LOST: "lost",
          pose_t.STATE_ORIENTATION_ONLY: "orientation_only"}
SCALE_SOURCES = {status_t.SCALE_SOURCE_NONE: "none", status_t.SCALE_SOURCE_CAMERA_HEIGHT: "camera height",
                 status_t.SCALE_SOURCE_WHEELS: "wheels", status_t.SCALE_SOURCE_FUSED: "fused"}


def yaw_pitch_roll_deg(w, x, y, z):
    """Z-Y-X Euler angles of the world-from-camera rotation, in degrees (for a quick read only)."""
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    return [math.degrees(a) for a in (yaw, pitch, roll)]


def on_pose(channel, data):
    m = pose_t.decode(data)
    ypr = yaw_pitch_roll_deg(*m.orientation)
    unit = "m" if m.scale_is_metric else "vo"
    print(f"{channel} #{m.frame_sequence} t={m.capture_time_us / 1e6:.3f}s {STATES.get(m.tracking_state, '?')} "
          f"pos=({m.position[0]:+.3f}, {m.position[1]:+.3f}, {m.position[2]:+.3f}) {unit} "
          f"ypr=({ypr[0]:+.1f}, {ypr[1]:+.1f}, {ypr[2]:+.1f}) deg inliers={m.inlier_count} "
          f"quality={m.quality:.2f}{' keyframe' if m.is_keyframe else ''} resets={m.reset_counter}", flush=True)


def on_status(channel, data):
    m = status_t.decode(data)
    sigma = f"{100 * m.scale_relative_sigma:.1f} %" if m.scale_relative_sigma < 1e29 else "unknown"
    slip = f"{100 * m.slip_ratio:.0f} %{' SLIPPING' if m.slipping else ''}" if m.slip_known else "unknown"
    metric = "metric" if m.scale_is_metric else "not metric"
    print(f"{channel} {m.message}\n  scale {m.metres_per_vo_unit:.5g} m per VO unit ({metric}, sigma {sigma}, "
          f"{SCALE_SOURCES.get(m.scale_source, '?')}: {m.scale_height_measurements} height + "
          f"{m.scale_wheel_measurements} wheel measurements, held {m.scale_held_s:.1f} s); slip {slip}; latency "
          f"{m.latency_mean_ms:.1f} ms mean, {m.latency_max_ms:.1f} ms max", flush=True)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--channel", default="VO_POSE")
    parser.add_argument("--status-channel", default="VO_STATUS", help="kuupvo.status_t channel ('': none)")
    parser.add_argument("--lcm-url", default=None, help="LCM URL (default: $LCM_DEFAULT_URL, else LCM's default)")
    parser.add_argument("--count", type=int, default=0, help="stop after this many poses (0: never)")
    args = parser.parse_args()
    lc = lcm.LCM(args.lcm_url) if args.lcm_url else lcm.LCM()
    received = [0]

    def handler(channel, data):
        on_pose(channel, data)
        received[0] += 1

    lc.subscribe(args.channel, handler)
    if args.status_channel:
        lc.subscribe(args.status_channel, on_status)
    try:
        while args.count == 0 or received[0] < args.count:
            lc.handle()
    except KeyboardInterrupt:
        pass


if __name__ == "__main__":
    main()
