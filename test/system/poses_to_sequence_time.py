#!/usr/bin/env python3
"""Restamps the poses kuupvod published in the system test's VM with the sequence's own times.

A live pose carries its frame's capture time on the VM's CLOCK_MONOTONIC (v4l2loopback stamps a frame when the
feeder writes it). kuupvo-feed's times log says when it wrote each frame of the sequence, so each pose belongs to
the last frame written at or before its capture time (within half a frame period; a pose that matches no frame is
an error). The output is a TUM trajectory on the sequence's clock, comparable with its groundtruth.txt.

    poses_to_sequence_time.py FEED_LOG POSES_TUM OUT_TUM
"""
import bisect
import sys


def main():
    feed_log, poses_file, out_file = sys.argv[1:4]
    written, sequence_time = [], []
    for line in open(feed_log):
        monotonic_ns, seq_s, _index = line.split()
        written.append(int(monotonic_ns) * 1e-9)
        sequence_time.append(float(seq_s))
    if len(written) < 2:
        sys.exit(f"{feed_log}: fewer than 2 frames written")
    period = (written[-1] - written[0]) / (len(written) - 1)
    out, offsets, unmatched = [], [], 0
    for line in open(poses_file):
        if line.startswith("#") or not line.strip():
            continue
        fields = line.split()
        stamp = float(fields[0])
        # The frame's write is logged just after write(2) returned, a little after v4l2loopback stamped it.
        i = bisect.bisect_right(written, stamp + 0.5 * period) - 1
        if i < 0 or abs(written[i] - stamp) > 0.5 * period:
            unmatched += 1
            continue
        offsets.append(written[i] - stamp)
        out.append(" ".join([f"{sequence_time[i]:.9f}"] + fields[1:]))
    if unmatched:
        sys.exit(f"{unmatched} poses match no frame the feeder wrote (period {period * 1e3:.1f} ms)")
    with open(out_file, "w") as f:
        f.write("\n".join(out) + "\n")
    offsets.sort()
    print(f"{len(out)} poses paired with the frames written; log time minus capture time: median "
          f"{offsets[len(offsets) // 2] * 1e3:.2f} ms, largest {max(offsets, key=abs) * 1e3:.2f} ms")


if __name__ == "__main__":
    main()
