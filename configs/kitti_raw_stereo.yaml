# Stereo visual odometry on a KITTI raw drive (synced or extract layout). Output in the IMU (body) frame, the
# frame of the OXTS ground truth the source provides.
#
#   fusion_host configs/kitti_raw_stereo.yaml --dataset .../2011_09_26/2011_09_26_drive_0013_sync --output run
include: sim_stereo.yaml
