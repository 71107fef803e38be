# The default scenario of scripts/demo: the paper's robot on the 1 m circle, driven open loop by
# the (v, omega) that should drive that circle: v = 2 pi R / T, omega = 2 pi / T for T = 20 s
# (v = 0.314 m/s, omega = 0.314 rad/s). The robot starts on the circle at (1, 0) facing +y,
# like the reference, and the command ramps up over 1 s to spare the wheels a step. With no
# feedback, what the physics adds (the ramp, slip, the motor's transient) shows up as error.
name: default
duration_s: 60
initial_pose: {x: 1.0, y: 0.0, theta: 1.5707963267948966}
reference:
  type: circle
  radius_m: 1.0
  center: [0, 0]
  period_s: 20
  direction: ccw
  start_phase_rad: 0
controller:
  name: open_loop
  mode: twist
  schedule: [[0, 0.3141592653589793, 0.3141592653589793]]
  ramp_s: 1.0
