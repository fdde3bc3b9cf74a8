#!/usr/bin/python3
"""Checks that a global correction moved the window and that tracking went on from it without a jump.

    check_follow.py CORRECTED.tum PLAIN.tum --after T --min-shift M --max-step M --max-drift M

Both trajectories are runs of one deterministic config on one dataset, CORRECTED with a synthetic loop at T s
after its first stamp. After T + 1 s, CORRECTED must be PLAIN moved rigidly by the correction C (estimated at the
first frame there): the shift |C.t| at least --min-shift, and every later frame within --max-drift of C·PLAIN.
From T - 1 s on, the motion between consecutive frames must be the same in both, within --max-step (the two runs'
frame-to-frame noise differs by a few cm): a tracker that snapped back to a landmark map or lidar map left behind
jumps by the whole correction (2.0 m when the stereo plugin ignores the global event's snapshot).
"""
import argparse
import sys

import numpy as np


def read_tum(path):
    rows = np.array([list(map(float, l.split())) for l in open(path) if l.strip() and not l.startswith("#")])
    return {round(r[0], 6): pose(r) for r in rows}


def pose(r):
    x, y, z, w = r[4:8]
    R = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, r[1:4]
    return T


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("corrected")
    ap.add_argument("plain")
    ap.add_argument("--after", type=float, required=True)
    ap.add_argument("--min-shift", type=float, required=True)
    ap.add_argument("--max-step", type=float, required=True)
    ap.add_argument("--max-drift", type=float, required=True)
    a = ap.parse_args()
    J, P = read_tum(a.corrected), read_tum(a.plain)
    stamps = sorted(set(J) & set(P))
    if len(stamps) < 20:
        sys.exit(f"FAIL: the runs share only {len(stamps)} stamps")
    t0 = stamps[0]
    later = [t for t in stamps if t >= t0 + a.after + 1.0]
    near = [t for t in stamps if t >= t0 + a.after - 1.0]
    if len(later) < 10:
        sys.exit(f"FAIL: only {len(later)} frames after the correction")
    C = J[later[0]] @ np.linalg.inv(P[later[0]])
    shift = np.linalg.norm(C[:3, 3])
    drift = max(np.linalg.norm((J[t] - C @ P[t])[:3, 3]) for t in later)
    step = max(np.linalg.norm((np.linalg.inv(J[s]) @ J[t])[:3, 3] - (np.linalg.inv(P[s]) @ P[t])[:3, 3])
               for s, t in zip(near, near[1:]))
    angle = np.degrees(np.arccos(np.clip((np.trace(C[:3, :3]) - 1) / 2, -1, 1)))
    print(f"correction: shift {shift:.3f} m, rotation {angle:.3f} deg; largest step difference {step:.4f} m over "
          f"{len(near)} frames; largest deviation from the moved plain run {drift:.4f} m over {len(later)} frames")
    failed = [f"shift {shift:.3f} < {a.min_shift}"] if shift < a.min_shift else []
    failed += [f"step {step:.4f} > {a.max_step}"] if step > a.max_step else []
    failed += [f"drift {drift:.4f} > {a.max_drift}"] if drift > a.max_drift else []
    if failed:
        sys.exit("FAIL: " + "; ".join(failed))
    print("ok   the window moved with the correction and tracking went on from it without a jump")


if __name__ == "__main__":
    main()
