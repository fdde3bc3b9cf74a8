# configs/sim_stereo_lidar_imu.yaml plus a synthetic loop closure (tests/plugins/loop_jolt.cpp): 12 s in, the
# current keyframe is tied to the one 8 s before it, displaced by 2 m, and a global solve moves the window with it.
# vio_run.sh's global_follow case compares this run with one without the loop.
include: ../../configs/sim_stereo_lidar_imu.yaml

plugins:
  loop_jolt:
    at: 12
    back: 8
    offset: [0.0, 2.0, 0.0]
