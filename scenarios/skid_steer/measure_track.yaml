# Measures a skid steer's effective track: an open-loop spin in place (left wheels -4 rad/s,
# right +4 rad/s, 20 s), and the metric effective_track_m, the track that makes the kinematics'
# turn rate r (wr - wl) / track fit the robot's over the tracking window (from t = 5 s, a quarter
# of the run: the spin-up is over within 1 s). Put what it
# prints in the robot's scenarios as robot.effective_track_m (docs/physics.md, "Skid steer"):
#
#     trackbench run scenarios/skid_steer/measure_track.yaml --out runs/track
#     grep effective_track_m runs/track/metrics.json
#
# For your own robot: --set robot.urdf=YOUR.urdf (and its package_path), on the floor it runs on
# (physics.ground_friction, physics.wheel_friction).
name: skid_steer_measure_track
duration_s: 20
robot:
  urdf: ../../models/skidbot.urdf
reference:
  type: line
  speed_mps: 0
controller:
  name: open_loop
  mode: wheel_speeds
  schedule: [[0, -4, 4]]
