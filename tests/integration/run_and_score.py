#!/usr/bin/python3
"""Runs fusion_host on a dataset, scores the trajectory with fusion_eval, and checks the figures against bounds.

    run_and_score.py --bin BIN --config CFG --dataset DIR --out OUT [--gt GT.tum] [--set KEY=VALUE ...]
                     --check 'ate_rmse_m<=0.5' --check 'endpoint_drift_pct<=1' ...

Figures: ate_rmse_m (se3-aligned), endpoint_drift_pct (final position error relative to the first pose, over the
ground-truth path length), displacement_ratio (first-to-last distance, estimate over ground truth), kitti_t_pct and kitti_r_deg_per_m (devkit, 100..800 m), rpe_rot_deg, frames, predicted_frames (frames the pose predictor stood in for), realtime, baseline_ate_rmse_m and
baseline_kitti_t_pct (--baseline: another run scored the same way; a bound may name a figure),
missing_poses (ground-truth stamps with no estimated pose), ate_ratio (ATE over the --baseline run's), any module
counter as counter:MODULE.NAME (0 when the module never counted it), the number of a module's degradation episodes
of one kind as episodes:MODULE.KIND, and how often a warning of one kind was raised as warnings:KIND (the kinds of
summary.json's warnings, e.g. stream.stereo.silent). All are printed on one line
so the test log keeps them.
"""
import argparse
import json
import operator
import os
import re
import subprocess
import sys

import numpy as np

OPS = {"<=": operator.le, ">=": operator.ge, "<": operator.lt, ">": operator.gt, "==": operator.eq}


def read_tum(path):
    rows = [list(map(float, l.split())) for l in open(path) if l.strip() and not l.startswith("#")]
    return np.array(rows)


def common_stamps(gt, est):
    """The rows of both at the stamps both have, so a late start or early end of the estimate does not count."""
    common = np.intersect1d(np.round(gt[:, 0], 6), np.round(est[:, 0], 6))
    return gt[np.isin(np.round(gt[:, 0], 6), common)], est[np.isin(np.round(est[:, 0], 6), common)]


def displacement_ratio(gt, est):
    """Straight-line distance from the first to the last position, estimate over ground truth: the scale error."""
    g, e = common_stamps(gt, est)
    return np.linalg.norm(e[-1, 1:4] - e[0, 1:4]) / np.linalg.norm(g[-1, 1:4] - g[0, 1:4])


def missing_poses(gt, est):
    """Ground-truth stamps within the estimate's span that have no estimated pose: frames lost on the way."""
    g = np.round(gt[:, 0], 6)
    inside = g[(g >= np.round(est[0, 0], 6)) & (g <= np.round(est[-1, 0], 6))]
    return int(np.sum(~np.isin(inside, np.round(est[:, 0], 6))))


def endpoint_drift_pct(gt, est):
    """Final position of each trajectory in the frame of its own first pose; the difference over the GT length."""
    def rel_end(t):
        return quat_to_rot(t[0, 4:8]).T @ (t[-1, 1:4] - t[0, 1:4])
    g, e = common_stamps(gt, est)
    length = np.sum(np.linalg.norm(np.diff(g[:, 1:4], axis=0), axis=1))
    return 100.0 * np.linalg.norm(rel_end(g) - rel_end(e)) / length


def slerp(q0, q1, f):
    d = np.dot(q0, q1)
    if d < 0:
        q1, d = -q1, -d
    if d > 0.9995:
        q = q0 + f * (q1 - q0)
    else:
        th = np.arccos(d)
        q = (np.sin((1 - f) * th) * q0 + np.sin(f * th) * q1) / np.sin(th)
    return q / np.linalg.norm(q)


def resample(gt, stamps):
    """The ground truth at the estimate's stamps (position linear, rotation slerp), for an estimate whose frames
    are another sensor's than the ground truth's (lidar scans against camera-stamped OXTS poses, a few ms apart)."""
    rows = []
    for t in stamps:
        if t < gt[0, 0] or t > gt[-1, 0]:
            continue
        i = min(max(int(np.searchsorted(gt[:, 0], t)), 1), len(gt) - 1)
        a, b = gt[i - 1], gt[i]
        f = (t - a[0]) / (b[0] - a[0])
        rows.append(np.concatenate([[t], a[1:4] + f * (b[1:4] - a[1:4]), slerp(a[4:8], b[4:8], f)]))
    return np.array(rows)


def quat_to_rot(q):
    x, y, z, w = q / np.linalg.norm(q)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--config", required=True)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--gt", help="ground truth (default: the ground_truth.tum fusion_host writes)")
    ap.add_argument("--set", action="append", default=[], help="fusion_host --set override")
    ap.add_argument("--check", action="append", default=[], help="FIGURE OP BOUND, e.g. ate_rmse_m<=0.5")
    ap.add_argument("--kitti", action="store_true", help="also the KITTI devkit metric")
    ap.add_argument("--baseline", help="another run's output folder, scored the same way: figures baseline_*")
    ap.add_argument("--gt-at-estimate", action="store_true",
                    help="interpolate the ground truth at the estimate's stamps (frames of another sensor)")
    a = ap.parse_args()

    cmd = [f"{a.bin}/fusion_host", a.config, "--dataset", a.dataset, "--output", a.out, "--quiet"]
    for s in a.set:
        cmd += ["--set", s]
    print("$", " ".join(cmd), flush=True)
    run = subprocess.run(cmd)
    if run.returncode != 0:
        sys.exit(f"FAIL: fusion_host exited with {run.returncode}")
    gt = a.gt or f"{a.out}/ground_truth.tum"
    if a.gt_at_estimate:
        est_stamps = read_tum(f"{a.out}/trajectory.tum")[:, 0]
        resampled = f"{a.out}/ground_truth_at_estimate.tum"
        np.savetxt(resampled, resample(read_tum(gt), est_stamps), fmt="%.9f")
        gt = resampled
    eval_cmd = [f"{a.bin}/fusion_eval", gt, f"{a.out}/trajectory.tum", "--json"] + (["--kitti"] if a.kitti else [])
    ev = json.loads(subprocess.run(eval_cmd, check=True, capture_output=True, text=True).stdout)
    summary = json.load(open(f"{a.out}/summary.json"))

    fig = {
        "ate_rmse_m": ev["ape"]["translation_m"]["rmse"],
        "rpe_rot_deg": ev["rpe"]["rotation_deg"]["rmse"],
        "endpoint_drift_pct": endpoint_drift_pct(read_tum(gt), read_tum(f"{a.out}/trajectory.tum")),
        "displacement_ratio": displacement_ratio(read_tum(gt), read_tum(f"{a.out}/trajectory.tum")),
        "frames": summary["frames"],
        "predicted_frames": summary["predicted_frames"],
        "keyframes": summary["keyframes"],
        "realtime": summary["realtime_factor"],
        "path_m": ev["path_length_m"]["ground_truth"],
        "missing_poses": missing_poses(read_tum(gt), read_tum(f"{a.out}/trajectory.tum")),
    }
    if a.baseline:
        if not os.path.isfile(f"{a.baseline}/trajectory.tum"):
            sys.exit(f"FAIL: baseline {a.baseline}/trajectory.tum is absent (its run comes first, in this case or a "
                     "CTest fixture)")
        base = json.loads(subprocess.run([f"{a.bin}/fusion_eval", a.gt or f"{a.baseline}/ground_truth.tum",
                                          f"{a.baseline}/trajectory.tum", "--json"] + (["--kitti"] if a.kitti else []),
                                         check=True, capture_output=True, text=True).stdout)
        fig["baseline_ate_rmse_m"] = base["ape"]["translation_m"]["rmse"]
        fig["ate_ratio"] = fig["ate_rmse_m"] / fig["baseline_ate_rmse_m"]
        if a.kitti:
            fig["baseline_kitti_t_pct"] = base["kitti"]["translation_error_pct"]
    if a.kitti:
        if not ev["kitti"]["available"]:
            sys.exit("FAIL: the trajectory is too short for the KITTI devkit metric")
        fig["kitti_t_pct"] = ev["kitti"]["translation_error_pct"]
        fig["kitti_r_deg_per_m"] = ev["kitti"]["rotation_error_deg_per_m"]

    def value(name):
        if name.startswith("counter:"):
            module, counter = name[len("counter:"):].split(".", 1)
            return summary["modules"].get(module, {}).get("counters", {}).get(counter, 0)
        if name.startswith("warnings:"):
            return sum(w["count"] for w in summary["warnings"] if w["kind"] == name[len("warnings:"):])
        if name.startswith("episodes:"):
            module, kind = name[len("episodes:"):].split(".", 1)
            return sum(e["kind"] == kind for e in summary["modules"].get(module, {}).get("episodes", []))
        return fig[name]

    failed = []
    checks = []
    for c in a.check:
        m = re.fullmatch(r"\s*([\w:.]+)\s*(<=|>=|==|<|>)\s*([-+0-9.eE]+|[A-Za-z_][\w:.]*)\s*", c)
        if not m:
            sys.exit(f"bad --check '{c}': expected FIGURE OP NUMBER or FIGURE OP FIGURE")
        name, op = m.group(1), m.group(2)
        bound = value(m.group(3)) if re.match(r"[A-Za-z_]", m.group(3)) else float(m.group(3))
        v = value(name)
        checks.append((name, v, op, bound))
        if not OPS[op](v, bound):
            failed.append(f"{name} = {v:.6g}, expected {op} {bound:g}")
    print("figures: " + ", ".join(f"{k}={v:.6g}" for k, v in fig.items()))
    for name, v, op, bound in checks:
        print(f"{'ok  ' if OPS[op](v, bound) else 'FAIL'} {name} = {v:.6g} ({op} {bound:g})")
    if failed:
        sys.exit("FAIL: " + "; ".join(failed))


if __name__ == "__main__":
    main()
