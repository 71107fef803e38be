# Every tracking controller on an open L-shaped route read from a CSV file (routes/l_shape.csv):
# a straight, a 90-degree arc of radius 0.5 m, a straight, and a stop at the end. The reference
# starts from rest, cruises at 0.3 m/s, slows for the arc (lateral acceleration at most
# 0.1 m/s^2: 0.224 m/s on it) and stops at the end with 0.5 m/s^2 limits; it arrives after
# 14.15 s. The metrics say whether each robot got there (route_complete, goal_reached_s).
name: route_l
duration_s: 40
initial_pose: {x: 0.0, y: 0.0, theta: 0.0}
reference:
  type: route
  file: routes/l_shape.csv
  cruise_speed_mps: 0.3
  accel_mps2: 0.5
  decel_mps2: 0.5
  lateral_accel_mps2: 0.1
inner_loop: {name: lqr_servo}
compare:
  - {name: polar, controller: {name: polar}}
  - {name: lqr_tracking, controller: {name: lqr_tracking}}
  - {name: kanayama, controller: {name: kanayama}}
  - {name: pure_pursuit, controller: {name: pure_pursuit}}
