# Table I of Cornejo et al. 2018, reproduced in physics: the same circle, robot and motor model
# under the two controllers. `trackbench compare scenarios/paper/table1.yaml` prints ours beside
# the paper's. The base scenario is circle_polar.yaml's; each run replaces its controller.
# Choices (speed, start pose, duration) and their reasons: scenarios/paper/circle_polar.yaml.
name: table1
duration_s: 200
initial_pose: {x: 1.0, y: 0.0, theta: 0.0}
reference:
  type: circle
  radius_m: 1.0
  center: [0, 0]
  period_s: 200
  direction: ccw
  start_phase_rad: 0
inner_loop:
  name: lqr_servo
  q: 0.98
  r: 30.2
compare:
  - name: polar
    controller: {name: polar, k_rho: 0.2, k_alpha: 0.39, k_beta: -0.1}
  - name: lqr
    controller: {name: lqr_tracking, q: [0.98, 0.98, 0.98], r: [30.2, 30.2]}
# Table I: "max norm of error vector" reads as hypot(max |ex|, max |ey|) (axis_max_norm_m), and
# the percentages as relative to the 1 m radius; the paper's runs start on the circle and its
# figures cover the whole run, start included: the run_* metrics. `compare` shows them only
# beside a run of this setup (an override that changes it drops them, and says which key).
paper_reference:
  polar: {run_axis_max_norm_m: 0.198, run_max_abs_ex_pct: 15.08, run_max_abs_ey_pct: 12.76}
  lqr: {run_axis_max_norm_m: 0.144, run_max_abs_ex_pct: 7.56, run_max_abs_ey_pct: 12.24}
