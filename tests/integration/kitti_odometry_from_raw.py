#!/usr/bin/python3
"""Lays out a synced KITTI raw drive as a KITTI odometry sequence, so the kitti_odometry source and its config run
on real images: the synced images are already rectified, as odometry's are.

    kitti_odometry_from_raw.py RAW_DRIVE_DIR OUT_DIR [SEQUENCE]

Writes OUT_DIR/sequences/NN/{image_0,image_1,velodyne (symlinked frames), calib.txt, times.txt} and OUT_DIR/poses/NN.txt:
P0..P3 are the drive's P_rect_00..03, Tr maps Velodyne points into the rectified cam0 frame, and the poses are
the devkit OXTS poses moved from the IMU to the rectified left camera, relative to its first pose.
"""
import datetime
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "sensors", "kitti_raw", "tests"))
from oxts_to_pose import oxts_poses  # noqa: E402


def read_calib(path):
    out = {}
    for line in open(path):
        key, _, value = line.partition(":")
        try:
            out[key.strip()] = np.array([float(v) for v in value.split()])
        except ValueError:
            pass  # calib_time and other text fields
    return out


def rigid(R, t):
    T = np.eye(4)
    T[:3, :3] = np.reshape(R, (3, 3))
    T[:3, 3] = t
    return T


def stamps(path):
    def parse(line):
        day, clock = line.strip().split(" ")
        hms, frac = clock.split(".")
        t = datetime.datetime.strptime(f"{day} {hms}", "%Y-%m-%d %H:%M:%S").replace(tzinfo=datetime.timezone.utc)
        return t.timestamp() + float("0." + frac)
    return [parse(l) for l in open(path) if l.strip()]


def main():
    drive, out = sys.argv[1], sys.argv[2]
    seq = sys.argv[3] if len(sys.argv) > 3 else "00"
    calib_dir = os.path.dirname(os.path.abspath(drive))
    c2c = read_calib(os.path.join(calib_dir, "calib_cam_to_cam.txt"))
    v2c = read_calib(os.path.join(calib_dir, "calib_velo_to_cam.txt"))
    i2v = read_calib(os.path.join(calib_dir, "calib_imu_to_velo.txt"))
    R_rect = np.eye(4)
    R_rect[:3, :3] = np.reshape(c2c["R_rect_00"], (3, 3))
    T_cam_velo = R_rect @ rigid(v2c["R"], v2c["T"])
    T_cam_imu = T_cam_velo @ rigid(i2v["R"], i2v["T"])

    seq_dir = os.path.join(out, "sequences", seq)
    os.makedirs(seq_dir, exist_ok=True)
    os.makedirs(os.path.join(out, "poses"), exist_ok=True)
    for src, dst in (("image_00", "image_0"), ("image_01", "image_1"), ("velodyne_points", "velodyne")):
        # Odometry names frames with 6 digits, raw with 10: link file by file.
        os.makedirs(os.path.join(seq_dir, dst), exist_ok=True)
        src_dir = os.path.abspath(os.path.join(drive, src, "data"))
        for name in sorted(os.listdir(src_dir)):
            stem, ext = os.path.splitext(name)
            link = os.path.join(seq_dir, dst, f"{int(stem):06d}{ext}")
            if not os.path.lexists(link):
                os.symlink(os.path.join(src_dir, name), link)
    with open(os.path.join(seq_dir, "calib.txt"), "w") as f:
        for i in range(4):
            f.write(f"P{i}: " + " ".join(f"{v:.12e}" for v in c2c[f"P_rect_0{i}"]) + "\n")
        f.write("Tr: " + " ".join(f"{v:.12e}" for v in T_cam_velo[:3, :].ravel()) + "\n")
    t = stamps(os.path.join(drive, "image_00", "timestamps.txt"))
    with open(os.path.join(seq_dir, "times.txt"), "w") as f:
        f.writelines(f"{s - t[0]:.9e}\n" for s in t)
    T_imu_cam = np.linalg.inv(T_cam_imu)
    poses = [P @ T_imu_cam for _, P in oxts_poses(drive)]
    first_inv = np.linalg.inv(poses[0])
    with open(os.path.join(out, "poses", f"{seq}.txt"), "w") as f:
        for P in poses[: len(t)]:
            f.write(" ".join(f"{v:.12e}" for v in (first_inv @ P)[:3, :].ravel()) + "\n")


if __name__ == "__main__":
    main()
