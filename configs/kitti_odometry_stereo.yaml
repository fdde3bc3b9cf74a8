# Stereo visual odometry on a KITTI odometry sequence. The body frame is the left camera (cam0), so the
# trajectory is in the frame of poses/NN.txt, the ground truth the source provides.
#
#   fusion_host configs/kitti_odometry_stereo.yaml --dataset .../dataset --set sources.kitti_odometry.sequence=05 \
#       --output run
graph:
  window_size: 10
  anchor_first_keyframe: true
  function_tolerance: 1.0e-3    # a window re-solved at every keyframe needs no tighter stop (KITTI error unchanged, half the time)

sources:
  kitti_odometry:
    # path: the folder holding sequences/ and poses/, given with --dataset
    sequence: "00"

plugins:
  stereo: {}
