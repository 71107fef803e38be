# Every tracking controller on a figure eight (lemniscate of Gerono, 2 m by 1 m, one lap in
# 60 s: peak speed about 0.15 m/s), starting 0.1 m off the path. `trackbench compare` runs all
# four; tests/sim/controllers_physics_test.cpp holds each to a bound.
name: figure_eight
duration_s: 60
initial_pose: {x: 0.0, y: -0.1, theta: 0.0}
reference:
  type: figure_eight
  half_width_m: 1.0
  center: [0, 0]
  period_s: 60
inner_loop: {name: lqr_servo}
compare:
  - {name: polar, controller: {name: polar}}
  - {name: lqr_tracking, controller: {name: lqr_tracking}}
  - {name: kanayama, controller: {name: kanayama}}
  - {name: pure_pursuit, controller: {name: pure_pursuit}}
