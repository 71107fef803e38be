# The nine tracking controllers on scenarios/route_l.yaml's L-shaped route (straight, arc, straight, stop), on a robot drawn per trial away from the model
# (plant mismatch and latency), the same draws for every controller (paired). Screening on the
# kinematic plant; scripts/controller_comparison.py runs the three of this folder, the Bullet
# confirmation and the compute-time runs, and writes docs/controller-comparison.md:
#
#   build/apps/trackbench experiment scenarios/experiments/controllers/route_l.yaml --out runs/controllers_route_l
#   # the Bullet confirmation (fewer trials: minutes per trial instead of seconds):
#   build/apps/trackbench experiment scenarios/experiments/controllers/route_l.yaml \
#       --set plant.model=bullet --set experiment.trials=10 --out runs/controllers_route_l_bullet
name: controllers_route_l
duration_s: 40
initial_pose: {x: 0.0, y: 0.0, theta: 0.0}
reference:
  type: route
  file: ../../routes/l_shape.csv
  cruise_speed_mps: 0.3
  accel_mps2: 0.5
  decel_mps2: 0.5
  lateral_accel_mps2: 0.1
plant: {model: kinematic}
inner_loop: {name: lqr_servo}
compare:
  # The paper's two, the two classics, and the five issue 22 added; each at its defaults.
  - {name: polar, controller: {name: polar}}
  - {name: lqr_tracking, controller: {name: lqr_tracking}}
  - {name: kanayama, controller: {name: kanayama}}
  - {name: pure_pursuit, controller: {name: pure_pursuit}}
  - {name: mpc_ltv, controller: {name: mpc_ltv}}
  - {name: nmpc, controller: {name: nmpc}}
  - {name: mppi, controller: {name: mppi}}
  - {name: regulated_pure_pursuit, controller: {name: regulated_pure_pursuit}}
  - {name: graceful, controller: {name: graceful}}
experiment:
  trials: 200
  seed: 2026
  draws:
    # The robot is not the model the controllers were given (they keep the nominal one):
    # wheel radii within about +-1 %, each wheel its own; the track +-3 %.
    plant.wheel_radius_scale_left: {dist: truncated_normal, mean: 1, std: 0.005, low: 0.985, high: 1.015}
    plant.wheel_radius_scale_right: {dist: truncated_normal, mean: 1, std: 0.005, low: 0.985, high: 1.015}
    plant.track_scale: {dist: truncated_normal, mean: 1, std: 0.01, low: 0.97, high: 1.03}
    # Each motor's DC gain within +-10 % and its bandwidth within +-30 % of the identified model.
    plant.motor_gain_scale_left: {dist: truncated_normal, mean: 1, std: 0.04, low: 0.9, high: 1.1}
    plant.motor_gain_scale_right: {dist: truncated_normal, mean: 1, std: 0.04, low: 0.9, high: 1.1}
    plant.motor_bandwidth_scale_left: {dist: truncated_normal, mean: 1, std: 0.1, low: 0.7, high: 1.3}
    plant.motor_bandwidth_scale_right: {dist: truncated_normal, mean: 1, std: 0.1, low: 0.7, high: 1.3}
    # 0 to 2 control periods (0 to 20 ms) between the command and the motors, and the encoder
    # the board reads the wheel speeds from.
    plant.latency_ticks: {dist: uniform_int, low: 0, high: 2}
    plant.encoder_counts_per_rev: {dist: choice, values: [512, 1024, 2048, 4096]}
