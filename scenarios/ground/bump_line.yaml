# Every tracking controller on the line of line.yaml across two planks on the floor: a 1 cm bump
# at x = 1.5 m and a 1.5 cm one at x = 2.5 m, each 0.3 m deep and 1.2 m wide. The wheels
# (r = 0.06 m) climb both; the caster (r = 0.02 m, frictionless) is pushed over them, which a
# plank of 2 cm, its radius, would stop (docs/physics.md, section Ground). The chassis rises by
# the plank's height (metrics.json: chassis_rise_max_m) and pitches while the caster is still
# below; the jolts show up as tracking error the level floor does not have.
name: bump_line
duration_s: 20
initial_pose: {x: 0.0, y: 0.2, theta: 0.0}
ground:
  boxes:
    - {size_m: [0.3, 1.2, 0.01], position_m: [1.5, 0.0]}
    - {size_m: [0.3, 1.2, 0.015], position_m: [2.5, 0.0]}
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
