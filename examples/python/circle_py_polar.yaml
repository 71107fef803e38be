# The paper's Table I polar run (scenarios/paper/circle_polar.yaml) with the polar law written in
# Python (polar.py): gives the built-in's trajectory.csv byte for byte (tests/python/test_cli.py).
#   build/apps/trackbench run examples/python/circle_py_polar.yaml
name: circle_py_polar
plugins: [polar.py]
duration_s: 200
initial_pose: {x: 1.0, y: 0.0, theta: 0.0}
reference:
  type: circle
  radius_m: 1.0
  center: [0, 0]
  period_s: 200
  direction: ccw
  start_phase_rad: 0
controller:
  name: py_polar
  k_rho: 0.2
  k_alpha: 0.39
  k_beta: -0.1
inner_loop:
  name: lqr_servo
  q: 0.98
  r: 30.2
