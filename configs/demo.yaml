# The demo (scripts/demo.sh): tightly coupled stereo visual-inertial odometry on the simulator's default sequence,
# deterministic so that its figures are reproducible bit for bit. configs/sim_gps.yaml is the GPS alternative.
include: sim_stereo_imu.yaml
scheduler:
  deterministic: true
