#!/usr/bin/env python3
"""Independent reference for the KITTI devkit's convertOxtsToPose (matlab/convertOxtsToPose.m), written from the
formulas, with numpy only. Reads <drive>/oxts/data/*.txt in file order and prints one pose per packet:
"<file index> r00 r01 r02 t0 r10 r11 r12 t1 r20 r21 r22 t2", the pose of the IMU in the first packet's frame.

  scale = cos(lat_0 * pi / 180)                  (Mercator scale from the first packet)
  t     = [scale * lon * pi * er / 180, scale * er * ln(tan((90 + lat) * pi / 360)), alt],  er = 6378137
  R     = Rz(yaw) @ Ry(pitch) @ Rx(roll)
  T_i'  = inv(T_0) @ T_i
"""
import os
import sys

import numpy as np


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def oxts_poses(drive):
    """(file index, 4x4 pose of the IMU in the first packet's frame) for every packet, in file order."""
    folder = os.path.join(drive, "oxts", "data")
    names = sorted(n for n in os.listdir(folder) if n.endswith(".txt"))
    er = 6378137.0
    scale = None
    origin_inv = None
    out = []
    for name in names:
        values = np.loadtxt(os.path.join(folder, name), ndmin=1)
        lat, lon, alt, roll, pitch, yaw = values[:6]
        if scale is None:
            scale = np.cos(lat * np.pi / 180.0)
        T = np.eye(4)
        T[:3, :3] = rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)
        T[:3, 3] = [scale * lon * np.pi * er / 180.0, scale * er * np.log(np.tan((90.0 + lat) * np.pi / 360.0)), alt]
        if origin_inv is None:
            origin_inv = np.linalg.inv(T)
        out.append((int(name[:-4]), origin_inv @ T))
    return out


def main():
    for index, P in oxts_poses(sys.argv[1]):
        print(index, " ".join(repr(float(x)) for x in P[:3, :].ravel()))


if __name__ == "__main__":
    main()
