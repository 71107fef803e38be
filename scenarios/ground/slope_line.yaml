# Every tracking controller on the line of line.yaml, driven up a 0.2 rad (11.5 degree) slope
# whose steepest ascent is along +x, starting 0.2 m to the side of the line. The reference and
# the pose the controllers see are planar (x, y, yaw): up the slope a wheel turning at v / r
# covers only v cos(0.2) = 0.98 v of planar distance, which the feedback has to make up. Holding
# and climbing cost each wheel m g sin(a) r / 2 = 2.95 * 9.81 * sin(0.2) * 0.06 / 2 = 0.172 N m
# of the 2 N m torque limit (docs/physics.md, section Ground; tests/sim/ground_test.cpp).
name: slope_line
duration_s: 20
initial_pose: {x: 0.0, y: 0.2, theta: 0.0}
ground:
  slope_rad: 0.2
  uphill_heading_rad: 0.0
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
