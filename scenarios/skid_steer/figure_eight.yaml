# The four-wheel skid steer (models/skidbot.urdf) on the figure eight of ../figure_eight.yaml
# (lemniscate 2 m by 1 m, one lap in 60 s), starting 0.1 m off the path, with its effective track
# as measured by measure_track.yaml on this floor (0.4896 m). tests/sim/skid_steer_test.cpp holds Kanayama
# to a cross-track bound.
name: skid_steer_figure_eight
duration_s: 60
initial_pose: {x: 0.0, y: -0.1, theta: 0.0}
robot:
  urdf: ../../models/skidbot.urdf
  effective_track_m: 0.49
reference:
  type: figure_eight
  half_width_m: 1.0
  center: [0, 0]
  period_s: 60
inner_loop: {name: lqr_servo}
compare:
  - {name: kanayama, controller: {name: kanayama}}
  - {name: pure_pursuit, controller: {name: pure_pursuit}}
