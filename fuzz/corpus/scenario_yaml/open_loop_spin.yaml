# Spin in place: left wheel -5 rad/s, right +5 rad/s for 10 s. Yaw rate r (wr - wl) / (2 b) =
# 0.06 * 10 / 0.55 = 1.0909 rad/s, axle midpoint at rest. The physics tests run this file.
duration_s: 10
reference:
  type: line
  speed_mps: 0
controller:
  name: open_loop
  mode: wheel_speeds
  schedule: [[0, -5, 5]]
