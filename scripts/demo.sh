#!/usr/bin/env bash
# The one-command demo: installs the Debian packages, builds (Release), simulates a stretch of the default sequence,
# fuses its stereo pairs and IMU (configs/demo.yaml), evaluates it and writes the trajectory plot.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
"$root/scripts/install-deps.sh"
# Only what the demo runs: the tests and benchmarks are built by scripts/test.sh.
BUILD_TARGETS="fusion_sim fusion_host fusion_eval lvio_kitti_raw lvio_stereo lvio_imu" "$root/scripts/build.sh"
bin="$root/build/bin"
out="${DEMO_OUTPUT:-$root/demo_output}"
frames="${DEMO_FRAMES:-200}"
data="${LVIO_DATA_DIR:-$root/../shared/data}"
trajectory=kitti00
if [[ ! -f "$data/kitti_odometry/poses/00.txt" ]]; then
  echo "demo: no KITTI odometry poses in $data; simulating the built-in urban loop instead of KITTI 00"
  trajectory=loop
fi
rm -rf "$out"
echo "demo: simulating $frames frames of $trajectory into $out/sim"
"$bin/fusion_sim" --out "$out/sim" --trajectory "$trajectory" --frames "$frames" --data-dir "$data" --quiet --force
drive=$(ls -d "$out"/sim/*/*_drive_*_extract | head -n 1)
"$bin/fusion_host" "$root/configs/demo.yaml" --dataset "$drive" --output "$out/run"
"$bin/fusion_eval" "$out/sim/ground_truth.tum" "$out/run/trajectory.tum" --plot "$out/run/trajectory.png" \
  --json "$out/run/evaluation.json"
echo "demo: trajectory plot in $out/run/trajectory.png, scores in $out/run/evaluation.json"
