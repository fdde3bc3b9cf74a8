# Stereo visual odometry on a KITTI odometry sequence. The body frame is the left camera (cam0), so the
# trajectory is in the frame of poses/NN.txt, the ground truth the source provides.
#
#   fusion_host configs/kitti_odometry_stereo.yaml --dataset .../dataset --set sources.kitti_odometry.sequence=05 \
#       --output run
graph:
  window_size: 10
  anchor_first_keyframe: true

sources:
  kitti_odometry:
    # path: the folder holding sequences/ and poses/, given with --dataset
    sequence: "00"

plugins:
  stereo: {}
