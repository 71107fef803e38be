# The paper's experiment (Cornejo et al. 2018, section V, Table I), polar-coordinates row:
# the robot tracks a circle of radius 1 m under the polar law (eqs 18-23, gains of eq 30), with
# the paper's LQR speed servo on each wheel (Figure 4: wheel-speed errors E1, E2 -> motor inputs).
#
# What the paper leaves open, chosen here (see docs/paper-reproduction.md):
# - Speed along the circle: one lap in 200 s (v_r = 2 pi / 200 = 0.0314 m/s). The polar law has
#   no feedforward, so it settles at a lag of about v_r / k_rho = 0.157 m behind the moving
#   target: at 200 s per lap that puts its error near the paper's 0.198 m (Table I's figure is
#   the norm of the two per-axis maxima, 0.22 m here); faster circles give larger errors.
# - Start pose: on the circle at (1, 0), heading 0 (along world x, a quarter turn off the
#   reference heading), at rest, so the LQR row has a start transient to recover from.
# - Duration: one lap.
name: circle_polar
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
  name: polar
  k_rho: 0.2
  k_alpha: 0.39
  k_beta: -0.1
inner_loop:
  name: lqr_servo
  q: 0.98
  r: 30.2
