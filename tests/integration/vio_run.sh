#!/usr/bin/env bash
# End-to-end odometry checks (issues 4 and 5), one CTest test per dataset and sensor set. Exits 77 (CTest: skipped) with the reason when the
# recorded excerpts are absent, as in a user's clone.
#
#   vio_run.sh BIN SRC WORK CASE
#
# CASE: sim_k00 (1000 frames of the simulator's KITTI 00 drive, stereo and stereo+IMU, KITTI devkit metric),
# sim_faults (2 s IMU dropout, 1 s camera blackout, determinism), sim_camera_drop (3 s camera drop), sim_texture_poor, kitti_raw_0013
# (real drive_0013, stereo and stereo+IMU), kitti_odometry_0013 (drive_0013 laid out as an odometry sequence), euroc (real EuRoC V1_01 start);
# lidar_sim_k00 (lidar+IMU, stereo+lidar+IMU and stereo+IMU with lidar depth against vio_sim_k00's stereo+IMU run), lidar_sim_faults (a lidar-
# degenerate corridor, a blind camera), lidar_kitti_raw_0013 (real drive_0013: lidar+IMU, stereo+lidar+IMU against
# vio_kitti_raw_0013's stereo+IMU, stereo with lidar depth against its stereo, lidar alone as an odometry sequence); global_follow (a synthetic loop closure
# moves the window: stereo+lidar+IMU with and without it).
set -euo pipefail
bin="$1" src="$2" work="$3" case="$4"
data="${LVIO_DATA_DIR:-$src/../shared/data}"
# Deterministic mode: the figures checked are the ones a rerun reproduces bit for bit (docs/benchmarks.md gives the
# threaded mode's, and its speed).
score=(/usr/bin/python3 "$src/tests/integration/run_and_score.py" --bin "$bin" --set scheduler.deterministic=true)
need() { [[ -e "$1" ]] || { echo "SKIP: $1 is absent (set LVIO_DATA_DIR or put the excerpts in ../shared/data)"; exit 77; }; }
mkdir -p "$work"

# sim NAME ARGS...: a fusion_sim sequence. A case holds one at a time: the one before is removed when it asks for
# another, and the last when it ends, since a 300-frame sequence with lidar is 0.7 GB and the suite's make 14 GB
# together. LVIO_KEEP_SIM=1 keeps them all, and reuses each in later runs while its arguments are the same.
sim_held=""
release_sim() { [[ "${LVIO_KEEP_SIM:-0}" == 1 || -z "$sim_held" ]] || rm -rf "$sim_held"; sim_held=""; }
trap release_sim EXIT
sim() {
  local name="$1"; shift
  local out="$work/$name" args="$*"
  [[ "$sim_held" == "$out" ]] || release_sim
  sim_held="$out"
  if [[ ! -f "$out/.args" || "$(cat "$out/.args")" != "$args" ]]; then
    rm -rf "$out"
    "$bin/fusion_sim" --out "$out" --data-dir "$data" --quiet "$@"
    echo "$args" > "$out/.args"
  fi
  sim_drive=$(ls -d "$out"/*/*_drive_*_extract | head -n 1)
  sim_truth="$out/ground_truth.tum"
}

case "$case" in
  sim_k00)
    need "$data/kitti_odometry/poses/00.txt"
    # KITTI error 0.53 % (stereo) and 0.58 % (stereo + IMU); with every match's depth (bearing_only_disparity 0)
    # 0.78 and 0.66 %. Issue 11 asks for 0.5 and 0.45 %. Small changes of settings move these by up to 0.18 %
    # (0.53-0.72 % and 0.53-0.68 % over five variants, docs/benchmarks.md), so the bounds leave room for that.
    sim k00_camera --frames 1000 --without lidar
    "${score[@]}" --config "$src/configs/sim_stereo.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/k00_stereo" --kitti --check 'kitti_t_pct<=0.8'
    "${score[@]}" --config "$src/configs/sim_stereo_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/k00_stereo_imu" --kitti --check 'kitti_t_pct<=0.75' --check 'kitti_r_deg_per_m<=0.005' \
      --check 'counter:imu.initialized>=1'
    ;;
  sim_faults)
    # A 2 s IMU dropout at 10 s (the IMU re-initializes over the next 10 keyframes) and a 1 s camera blackout at
    # 26 s, bridged by the IMU's prediction: its 10 frames are the IMU's, flagged, and KLT tracks through the gap.
    # Twice, to check that deterministic mode repeats itself bit for bit.
    need "$data/kitti_odometry/poses/00.txt"
    sim faults --frames 340 --without lidar --drop imu:10:12 --drop camera:26:27
    for run in a b; do
      "${score[@]}" --config "$src/configs/sim_stereo_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
        --out "$work/faults_$run" --check 'ate_rmse_m<=1.0' \
        --check 'counter:stereo.tracking_losses==0' --check 'counter:imu.gaps==1' --check 'counter:imu.initialized==2' \
        --check 'frames==340' --check 'predicted_frames==10'
    done
    cmp "$work/faults_a/trajectory.tum" "$work/faults_b/trajectory.tum" ||
      { echo "FAIL: deterministic mode gave two different trajectories"; exit 1; }
    echo "ok   deterministic: both runs wrote the same trajectory, byte for byte"
    ;;
  sim_camera_drop)
    # A 3 s camera drop at 15 s, stereo + IMU (issue 11): every frame is written, the 30 in the gap predicted by the
    # IMU; tracking restarts at the IMU's pose when the images return. The clean run of these frames has an ATE of
    # 0.26 m, this one 0.34 m (1.29x; docs/benchmarks.md, eleventh session); the bound guards that. At 1e-7 below
    # the drop is 1.51x its clean run (0.43 against 0.28 m).
    need "$data/kitti_odometry/poses/00.txt"
    sim camera_drop --frames 300 --without lidar --drop camera:15:18
    "${score[@]}" --config "$src/configs/sim_stereo_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/camera_drop_run" --check 'ate_rmse_m<=0.45' --check 'frames==300' --check 'predicted_frames==30' \
      --check 'counter:stereo.gap_restarts==1' --check 'counter:stereo.tracking_losses==0' \
      --check 'episodes:stereo.texture_poor==0'
    # The same at a tight solver tolerance, where the accelerometer bias once walked to 1.5 m/s² (true 0.03) before
    # the outage and its IMU bridge drifted metres: 1.57 m then, 0.43 m with the initializer's bias priors kept.
    "${score[@]}" --config "$src/configs/sim_stereo_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/camera_drop_tight" --set graph.function_tolerance=1e-7 --check 'ate_rmse_m<=0.6' \
      --check 'frames==300' --check 'predicted_frames==30'
    ;;
  sim_texture_poor)
    # Flat grey facades, ground and vegetation along 10-18 s (issue 11): tracking thins out to a third of its usual
    # points for seconds from 7 s (they come into view early), and over 300 frames ATE more than doubles (0.54 m
    # against 0.21 m clean, docs/benchmarks.md). That must not be silent: the stereo plugin reports a texture_poor
    # episode with its span (summary.json modules.stereo.episodes). 140 frames reach it (7.3-10.7 s).
    need "$data/kitti_odometry/poses/00.txt"
    sim texture_poor --frames 140 --without lidar --texture-poor 10:18
    "${score[@]}" --config "$src/configs/sim_stereo_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/texture_poor_run" --check 'frames==140' --check 'episodes:stereo.texture_poor>=1'
    ;;
  kitti_raw_0013)
    # Real KITTI raw, 60 synced frames (about 68 m, OXTS RTK ground truth); the synced OXTS IMU runs at 10 Hz.
    # Issue 4 asks for an end-point drift <= 1 %; it is 2.8 % here, so the drift bound guards today's figure.
    # Stereo matches are 0.2-0.3 px short of the Velodyne's disparity: far points, under 8 px, keep their bearing
    # but give no depth (bearing_only_disparity). With every match's depth, as the baseline here: ATE 0.350 m,
    # displacement ratio 1.019; bearing-only: 0.273 m, 1.013 (plugins/stereo/README.md). Over six variants of
    # settings bearing-only was always the better: 0.25-0.33 m, ratio 1.012-1.016, against 0.35-0.38 m, 1.017-1.019.
    drive="$data/kitti_raw/2011_09_26/2011_09_26_drive_0013_sync"
    need "$drive/image_00"
    "${score[@]}" --config "$src/configs/kitti_raw_stereo.yaml" --dataset "$drive" --out "$work/0013_stereo_all_depths" \
      --set plugins.stereo.bearing_only_disparity=0 --check 'frames==60'
    "${score[@]}" --config "$src/configs/kitti_raw_stereo.yaml" --dataset "$drive" --out "$work/0013_stereo" \
      --baseline "$work/0013_stereo_all_depths" --check 'ate_rmse_m<=0.36' --check 'ate_rmse_m<baseline_ate_rmse_m' \
      --check 'displacement_ratio<=1.017' --check 'endpoint_drift_pct<=3.5' --check 'frames==60'
    # Stereo + IMU at the stereo's keyframe rate, the IMU initialized after 3 s: 0.28 m, 0.24-0.32 m over the
    # variants (0.32-0.38 m with every depth).
    "${score[@]}" --config "$src/configs/kitti_raw_stereo_imu.yaml" --dataset "$drive" --out "$work/0013_stereo_imu" \
      --check 'ate_rmse_m<=0.36' --check 'endpoint_drift_pct<=3.5' --check 'frames==60' \
      --check 'counter:imu.initialized>=1'
    ;;
  kitti_odometry_0013)
    # The same drive laid out as a KITTI odometry sequence: the body is the left camera, as in poses/NN.txt.
    drive="$data/kitti_raw/2011_09_26/2011_09_26_drive_0013_sync"
    need "$drive/image_00"
    rm -rf "$work/odometry_0013"
    /usr/bin/python3 "$src/tests/integration/kitti_odometry_from_raw.py" "$drive" "$work/odometry_0013"
    "${score[@]}" --config "$src/configs/kitti_odometry_stereo.yaml" --dataset "$work/odometry_0013" \
      --out "$work/odometry_0013_run" --check 'ate_rmse_m<=0.5' --check 'endpoint_drift_pct<=3.5' --check 'frames==60'
    ;;
  euroc)
    need "$data/euroc_v101/mav0/cam0"
    # The excerpt's 20 pairs (1 s) are at standstill: with a keyframe per frame pair the IMU must initialize from
    # rest over 10 keyframes, and the estimate must stay put.
    "${score[@]}" --config "$src/configs/euroc_stereo_imu.yaml" --dataset "$data/euroc_v101" --out "$work/euroc_v101" \
      --set plugins.stereo.keyframe_interval=0.09 --set sources.euroc.max_frames=20 \
      --check 'ate_rmse_m<=0.01' --check 'counter:imu.initialized==1' --check 'frames==20'
    ;;
  lidar_sim_k00)
    need "$data/kitti_odometry/poses/00.txt"
    sim k00 --frames 1000
    "${score[@]}" --config "$src/configs/sim_lidar_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/k00_lidar_imu" --kitti --check 'kitti_t_pct<=1.0' --check 'counter:imu.initialized>=1'
    # The stereo+IMU run is vio_sim_k00's (a CTest fixture), on the same sequence.
    "${score[@]}" --config "$src/configs/sim_stereo_lidar_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/k00_stereo_lidar_imu" --kitti --baseline "$work/k00_stereo_imu" \
      --check 'kitti_t_pct<=0.8' --check 'kitti_t_pct<baseline_kitti_t_pct' --check 'counter:imu.initialized>=1'
    # Stereo + IMU with the lidar for landmark depths only (no lidar factors): 0.58 % -> 0.30 % (docs/benchmarks.md).
    "${score[@]}" --config "$src/configs/sim_stereo_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/k00_stereo_imu_lidar_depth" --kitti --baseline "$work/k00_stereo_imu" \
      --set plugins.stereo.lidar_depth=true --set plugins.stereo.channels.lidar=velodyne \
      --check 'kitti_t_pct<=0.5' --check 'kitti_t_pct<baseline_kitti_t_pct' --check 'counter:stereo.lidar_depths>=10000'
    ;;
  global_follow)
    # A synthetic loop closure 12 s in displaces the current keyframe by 2 m (tests/integration/loop_jolt.yaml):
    # the window, its landmarks and the lidar map must move with it, and tracking go on from there without a jump.
    need "$data/kitti_odometry/poses/00.txt"
    sim follow --frames 250
    "${score[@]}" --config "$src/configs/sim_stereo_lidar_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/follow_plain" --check 'frames==250'
    "${score[@]}" --config "$src/tests/integration/loop_jolt.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/follow_loop" --check 'frames==250' --check 'counter:loop_jolt.loops==1' \
      --check 'counter:stereo.tracking_losses==0'
    /usr/bin/python3 "$src/tests/integration/check_follow.py" "$work/follow_loop/trajectory.tum" \
      "$work/follow_plain/trajectory.tum" --after 12 --min-shift 1.5 --max-step 0.2 --max-drift 0.3
    ;;
  lidar_sim_faults)
    # 10 s of featureless walled corridor from 10 s (two turns and a climb): the estimate must not run off along
    # it, and the lidar reports the sweeps whose surfaces leave a direction unconstrained. Its forward error over
    # 1 s is twice the clean drive's there, but only 1-3 registrations fall under the per-match threshold; the
    # corridor measure (the axis known 4 times worse than across it) reports 11.5-18 s (lidar) and 13.5-18 s
    # (lidar + IMU), from 14 and 11 keyframes (docs/benchmarks.md, twelfth session).
    need "$data/kitti_odometry/poses/00.txt"
    sim corridor --frames 300 --lidar-degenerate 10:20
    "${score[@]}" --config "$src/configs/sim_lidar_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/corridor_lidar_imu" --check 'ate_rmse_m<=0.5' --check 'frames==300' \
      --check 'counter:lidar.degenerate_scans>=1' --check 'episodes:lidar.degenerate>=1' \
      --check 'counter:lidar.corridor_scans>=6'
    "${score[@]}" --config "$src/configs/sim_lidar.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/corridor_lidar" --check 'ate_rmse_m<=0.5' --check 'frames==300' \
      --check 'counter:lidar.degenerate_scans>=1' --check 'episodes:lidar.degenerate>=1' \
      --check 'counter:lidar.corridor_scans>=8'
    # A straight, level 272 m corridor (3-37 s of a straight drive at 8 m/s): its middle is degenerate along the
    # axis for the lidar, which must say so for most of it, in one episode (one warning, not one per keyframe), and
    # lidar + IMU must not run off.
    /usr/bin/python3 -c "import sys; sys.stdout.writelines(f'1 0 0 0 0 1 0 0 0 0 1 {0.8 * i:.6f}\\n' for i in range(420))" \
      > "$work/straight_poses.txt"
    sim straight --trajectory "$work/straight_poses.txt" --frames 400 --lidar-degenerate 3:37
    "${score[@]}" --config "$src/configs/sim_lidar_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/straight_lidar_imu" --check 'ate_rmse_m<=0.5' --check 'counter:lidar.degenerate_scans>=20' \
      --check 'episodes:lidar.degenerate==1'
    "${score[@]}" --config "$src/configs/sim_lidar.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/straight_lidar" --check 'ate_rmse_m<=0.5' --check 'counter:lidar.degenerate_scans>=20' \
      --check 'episodes:lidar.degenerate==1'
    sim blind --frames 300 --drop camera:10:13
    "${score[@]}" --config "$src/configs/sim_stereo_lidar_imu.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/blind_stereo_lidar_imu" --check 'ate_rmse_m<=0.5' --check 'counter:lidar.keyframes_made>=2' \
      --check 'frames==300'
    ;;
  lidar_kitti_raw_0013)
    # Real KITTI raw drive_0013 (about 68 m, OXTS RTK ground truth). The lidar-driven runs write a pose per scan,
    # a few ms off the camera-stamped ground truth, which is interpolated at their stamps.
    drive="$data/kitti_raw/2011_09_26/2011_09_26_drive_0013_sync"
    need "$drive/velodyne_points"
    # A clean drive raises no degenerate warning (a registration against the one-sweep map at the start is not one).
    "${score[@]}" --config "$src/configs/kitti_raw_lidar_imu.yaml" --dataset "$drive" --out "$work/0013_lidar_imu" \
      --gt-at-estimate --check 'ate_rmse_m<=0.3' --check 'counter:imu.initialized>=1' --check 'frames==60' \
      --check 'warnings:lidar.degenerate==0'
    # The stereo+IMU run is vio_kitti_raw_0013's (a CTest fixture), on the same data.
    "${score[@]}" --config "$src/configs/kitti_raw_stereo_lidar_imu.yaml" --dataset "$drive" \
      --out "$work/0013_stereo_lidar_imu" --baseline "$work/0013_stereo_imu" \
      --check 'ate_rmse_m<=0.25' --check 'ate_rmse_m<baseline_ate_rmse_m' --check 'counter:imu.initialized>=1' \
      --check 'frames==60' --check 'counter:stereo.lidar_depths>=500'
    # Stereo with the lidar for landmark depths only, against stereo with every match's depth (vio_kitti_raw_0013's
    # run): the scale bias of stereo alone (displacement ratio 1.017-1.019) goes (0.999-1.002), ATE 0.32-0.35 ->
    # 0.18-0.23 m over solver tolerances. Both give every match its depth: with far points bearing-only (the
    # default) the lidar-depth run is 0.244 m, ratio 1.013, as a lidar return reaches only a fifth of the landmarks.
    "${score[@]}" --config "$src/configs/kitti_raw_stereo.yaml" --dataset "$drive" --out "$work/0013_stereo_lidar_depth" \
      --baseline "$work/0013_stereo_all_depths" --set plugins.stereo.bearing_only_disparity=0 \
      --set plugins.stereo.lidar_depth=true --set plugins.stereo.channels.lidar=velodyne \
      --set plugins.stereo.exposure=lidar_trigger --check 'ate_rmse_m<=0.25' --check 'ate_rmse_m<baseline_ate_rmse_m' \
      --check 'displacement_ratio>=0.988' --check 'displacement_ratio<=1.012' --check 'frames==60'
    rm -rf "$work/odometry_0013_lidar"
    /usr/bin/python3 "$src/tests/integration/kitti_odometry_from_raw.py" "$drive" "$work/odometry_0013_lidar"
    "${score[@]}" --config "$src/configs/kitti_odometry_lidar.yaml" --dataset "$work/odometry_0013_lidar" \
      --out "$work/odometry_0013_lidar_run" --check 'ate_rmse_m<=0.3' --check 'frames==60'
    ;;
  fault_matrix)
    # Issue 12's fault matrix: each fault against the run of the same drive without it, for the configs the
    # sensor serves. Every case must keep a pose per frame, raise the warning that names the fault, and stay
    # within a bound on its ATE ratio to the clean run; the measured ratios are in docs/benchmarks.md.
    need "$data/kitti_odometry/poses/00.txt"
    fm() {  # fm SIM CONFIG BOUND CHECK...: one case against the clean run of CONFIG
      local name="$1" cfg="$2" bound="$3"; shift 3
      sim "fm_$name" --frames 300 ${sim_args[$name]}
      "${score[@]}" --config "$src/configs/$cfg.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
        --out "$work/fm_${name}_$cfg" --baseline "$work/fm_clean_$cfg" \
        --check "ate_ratio<=$bound" --check 'missing_poses==0' --check 'frames==300' "$@"
    }
    declare -A sim_args=([clean]="" [camera1]="--without lidar --drop camera:10:11" [camera3]="--drop camera:10:13"
                         [imu2]="--drop imu:10:12" [lidar3]="--drop lidar:10:13" [corridor]="--lidar-degenerate 10:20"
                         [texture5]="--without lidar --texture-poor 10:15")
    sim fm_clean --frames 300
    for cfg in sim_stereo_imu sim_stereo_lidar_imu sim_lidar_imu; do
      "${score[@]}" --config "$src/configs/$cfg.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
        --out "$work/fm_clean_$cfg" --check 'missing_poses==0' --check 'frames==300' \
        --check 'episodes:lidar.degenerate==0'
    done
    fm camera1 sim_stereo_imu 1.7 --check 'warnings:stream.stereo.silent==1' --check 'predicted_frames==10'
    fm camera3 sim_stereo_imu 1.7 --check 'warnings:stream.stereo.silent==1' --check 'warnings:stereo.image_gap==1'
    fm camera3 sim_stereo_lidar_imu 1.4 --check 'warnings:stream.stereo.silent==1'
    fm imu2 sim_stereo_imu 1.3 --check 'warnings:imu.gap==1'
    fm imu2 sim_stereo_lidar_imu 2.0 --check 'warnings:imu.gap==1'
    fm lidar3 sim_lidar_imu 2.2 --check 'warnings:stream.velodyne.silent==1' --check 'predicted_frames==30'
    fm lidar3 sim_stereo_lidar_imu 1.4 --check 'warnings:stream.velodyne.silent==1'
    fm corridor sim_lidar_imu 1.3 --check 'episodes:lidar.degenerate>=1'
    # Tracking keeps over half its usual points through 5 s of grey (more keyframes, not a worse estimate), so no
    # texture_poor episode opened here on machine B; vio_sim_texture_poor's 8 s stretch checks that one opens.
    fm texture5 sim_stereo_imu 1.3
    # GPS with the vehicle motion model, the only GPS config: no lidar, and images (at one sample per pixel) only
    # as the clock. Without odometry a 60 s blackout is 60 s of constant-velocity dead reckoning, whose error is
    # the luck of the velocity it starts from (124 and 164 m for two versions of the same start), so its bound
    # only guards against worse. 20 % multipath is 1.5x on this drive, 2.2x and 5.1x with --seed 2 and 3
    # (docs/benchmarks.md, ninth session).
    sim fm_gps_clean --frames 1000 --without lidar --supersample 1
    "${score[@]}" --config "$src/configs/sim_gps.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/fm_gps_clean_sim_gps" --check 'missing_poses==0' --check 'frames==1000' --check 'warnings:gps.fixes_rejected==0'
    sim fm_gps_blackout --frames 1000 --without lidar --supersample 1 --drop gps:20:80
    "${score[@]}" --config "$src/configs/sim_gps.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/fm_gps_blackout_sim_gps" --baseline "$work/fm_gps_clean_sim_gps" --check 'ate_ratio<=400' --check 'missing_poses==0' \
      --check 'frames==1000' --check 'warnings:stream.gps.silent==1'
    sim fm_gps_multipath --frames 1000 --without lidar --supersample 1 --gps-outliers 0.2
    "${score[@]}" --config "$src/configs/sim_gps.yaml" --dataset "$sim_drive" --gt "$sim_truth" \
      --out "$work/fm_gps_multipath_sim_gps" --baseline "$work/fm_gps_clean_sim_gps" --check 'ate_ratio<=2.5' --check 'missing_poses==0' \
      --check 'frames==1000' --check 'warnings:gps.fixes_rejected>=1'
    ;;
  *)
    echo "unknown case '$case'"; exit 2 ;;
esac
