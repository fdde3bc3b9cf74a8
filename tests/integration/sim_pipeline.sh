#!/usr/bin/env bash
# The demo's pipeline on a short stretch of the built-in loop (no data files): fusion_sim writes a KITTI raw
# extract drive, the kitti_raw reader must turn its OXTS back into the simulator's exact ground truth, and
# fusion_host with configs/demo.yaml must track it, as scored by fusion_eval.
set -euo pipefail
bin="$1" src="$2" work="$3"
rm -rf "$work" && mkdir -p "$work"
"$bin/fusion_sim" --out "$work/sim" --trajectory loop --frames 60 --quiet --force
drive=$(ls -d "$work"/sim/*/*_drive_*_extract | head -n 1)
"$bin/fusion_host" "$src/configs/demo.yaml" --dataset "$drive" --output "$work/run" --quiet
score() {  # score GT EST ALIGN FIELD... -> prints the value
  "$bin/fusion_eval" "$1" "$2" --align "$3" --json > "$work/eval.json"
  /usr/bin/python3 -c "import json,sys; d=json.load(open('$work/eval.json')); print(d$4)"
}
check() {  # check NAME VALUE LIMIT
  /usr/bin/python3 -c "import sys; v=float('$2'); sys.exit(0 if v < $3 else 1)" ||
    { echo "FAIL: $1 = $2, expected < $3"; exit 1; }
  echo "ok: $1 = $2 (< $3)"
}
# The reader's devkit OXTS conversion reproduces the simulator's ground truth.
gt_diff=$(score "$work/sim/ground_truth.tum" "$work/run/ground_truth.tum" none "['ape']['translation_m']['rmse']")
check "reader ground truth vs simulator ground truth [m]" "$gt_diff" 0.001
# Stereo + IMU on the simulated drive.
ate=$(score "$work/sim/ground_truth.tum" "$work/run/trajectory.tum" se3 "['ape']['translation_m']['rmse']")
check "ATE rmse [m]" "$ate" 0.1
rpe_rot=$(score "$work/sim/ground_truth.tum" "$work/run/trajectory.tum" se3 "['rpe']['rotation_deg']['rmse']")
check "RPE rotation rmse [deg]" "$rpe_rot" 0.1
