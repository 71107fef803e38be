# Both wheels commanded at 5 rad/s for 10 s: the robot should drive r w t = 0.06 * 5 * 10 = 3 m
# straight along x. The physics tests run this file.
duration_s: 10
initial_pose: {x: 0, y: 0, theta: 0}
reference:
  type: line          # only for the error columns; the open-loop command ignores it
  speed_mps: 0.3
controller:
  name: open_loop
  mode: wheel_speeds
  schedule: [[0, 5, 5]]
