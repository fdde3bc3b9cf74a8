# Tightly coupled stereo visual-inertial odometry on a simulated drive: sim_stereo.yaml plus the IMU plugin on the
# simulator's 100 Hz OXTS-like IMU (KITTI OXTS noise). The IMU initializes over the first 10 keyframes, then
# predicts the pose the tracker seeds KLT with, and its preintegration factors join the visual ones in one window.
#
#   fusion_host configs/sim_stereo_imu.yaml --dataset sim/2011_09_26/2011_09_26_drive_9001_extract --output run
include: sim_stereo.yaml

plugins:
  imu: {}
