#!/usr/bin/env python3
"""Seeds for scripts/fuzz.sh cut from the real recordings in ../shared/data (or $LVIO_DATA_DIR).

  fuzz_seeds.py TARGET OUT              write TARGET's real seeds into OUT (nothing if the data is absent)
  fuzz_seeds.py --drop-real TARGET DIR OWN
                                        delete from DIR every input that holds a 16-byte run of a real seed, other
                                        than the runs our own inputs in OWN (the stored corpus before the merge,
                                        e.g. a file format's header line) also hold

The data's README forbids committing any of it, and a merged corpus can keep a real file nearly as it was; the
second form is what keeps the stored corpus free of it.
"""
import glob
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.environ.get("LVIO_DATA_DIR", os.path.join(ROOT, "..", "shared", "data"))
CUT = b"\n@@@@\n"
WINDOW = 16


def read(path, limit=None):
    with open(path, "rb") as f:
        return f.read() if limit is None else f.read(limit)


def head(path, lines):
    return b"".join(read(path).splitlines(keepends=True)[:lines])


def seeds(target):
    """(name, bytes) pairs; empty when the data is absent."""
    raw = os.path.join(DATA, "kitti_raw", "2011_09_26")
    drive = os.path.join(raw, "2011_09_26_drive_0013_sync")
    euroc = os.path.join(DATA, "euroc_v101", "mav0")
    odo = os.path.join(DATA, "kitti_odometry")
    out = []
    if target == "kitti_calib" and os.path.isdir(raw):
        parts = [read(os.path.join(raw, f"calib_{n}.txt")).rstrip(b"\n") for n in ("cam_to_cam", "imu_to_velo", "velo_to_cam")]
        out.append(("drive_0013", CUT.join(parts) + b"\n"))
    elif target == "kitti_oxts" and os.path.isdir(drive):
        files = sorted(glob.glob(os.path.join(drive, "oxts", "data", "*.txt")))
        out.append(("oxts_5", b"".join(read(f) for f in files[:5])))
    elif target == "kitti_timestamps" and os.path.isdir(drive):
        for stream in ("image_00", "velodyne_points", "oxts"):
            out.append((stream, head(os.path.join(drive, stream, "timestamps.txt"), 20)))
    elif target == "kitti_velodyne" and os.path.isdir(drive):
        scans = sorted(glob.glob(os.path.join(drive, "velodyne_points", "data", "*.bin")))
        out.append(("scan_2048", read(scans[0], 2048 * 16)))
    elif target == "euroc_csv" and os.path.isdir(euroc):
        out.append(("cam0", head(os.path.join(euroc, "cam0", "data.csv"), 12)))
        out.append(("imu0", head(os.path.join(euroc, "imu0", "data.csv"), 20)))
        out.append(("groundtruth", head(os.path.join(euroc, "state_groundtruth_estimate0", "data.csv"), 10)))
    elif target == "euroc_sensor_yaml" and os.path.isdir(euroc):
        for s in ("cam0", "cam1", "imu0"):
            out.append((s, read(os.path.join(euroc, s, "sensor.yaml"))))
    elif target == "trajectory":
        if os.path.isdir(odo):
            out.append(("kitti_00", head(os.path.join(odo, "poses", "00.txt"), 10) + CUT +
                        head(os.path.join(odo, "sequences", "00", "times.txt"), 10)))
        if os.path.isdir(euroc):
            out.append(("euroc_groundtruth", head(os.path.join(euroc, "state_groundtruth_estimate0", "data.csv"), 10)))
    return out


def main(argv):
    if len(argv) == 5 and argv[1] == "--drop-real":
        def runs(data):
            return {data[i:i + WINDOW] for i in range(0, max(1, len(data) - WINDOW + 1))}
        windows = set()
        for _, data in seeds(argv[2]):
            windows.update(runs(data))
        for path in glob.glob(os.path.join(argv[4], "*")):
            windows.difference_update(runs(read(path)))
        dropped = 0
        for path in glob.glob(os.path.join(argv[3], "*")):
            data = read(path)
            if any(data[i:i + WINDOW] in windows for i in range(0, max(1, len(data) - WINDOW + 1))):
                os.remove(path)
                dropped += 1
        print(f"fuzz_seeds: dropped {dropped} input(s) holding real data from {argv[3]}")
        return 0
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    os.makedirs(argv[2], exist_ok=True)
    found = seeds(argv[1])
    for name, data in found:
        with open(os.path.join(argv[2], name), "wb") as f:
            f.write(data)
    if not found:
        print(f"fuzz_seeds: no real seeds for {argv[1]} ({DATA} absent or none apply)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
