# Every tracking controller on a straight line along x at 0.2 m/s for 20 s, starting 0.2 m to
# the side of it. tests/sim/controllers_physics_test.cpp holds each to a bound.
name: line
duration_s: 20
initial_pose: {x: 0.0, y: 0.2, theta: 0.0}
reference:
  type: line
  start: [0, 0]
  heading_rad: 0
  speed_mps: 0.2
inner_loop: {name: lqr_servo}
compare:
  - {name: polar, controller: {name: polar}}
  - {name: lqr_tracking, controller: {name: lqr_tracking}}
  - {name: kanayama, controller: {name: kanayama}}
  - {name: pure_pursuit, controller: {name: pure_pursuit}}
