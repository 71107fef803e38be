# Table I's two controllers (scenarios/paper/table1.yaml) on a robot that is not quite the model:
# each wheel's radius, the track, the command latency and the encoder resolution drawn per trial,
# the same draws for both controllers (paired). The controllers keep the nominal model.
#
#   build/apps/trackbench experiment scenarios/experiments/table1_robustness.yaml --out runs/t1
#   # screening on the kinematic plant (seconds instead of minutes):
#   build/apps/trackbench experiment scenarios/experiments/table1_robustness.yaml \
#       --set plant.model=kinematic --out runs/t1_kinematic
#
# It prints the paired verdict; runs/t1/summary.md has the tables, runs/t1/plots the figures.
name: table1_robustness
duration_s: 200
initial_pose: {x: 1.0, y: 0.0, theta: 0.0}
reference: {type: circle, radius_m: 1.0, center: [0, 0], period_s: 200, direction: ccw, start_phase_rad: 0}
inner_loop: {name: lqr_servo, q: 0.98, r: 30.2}
compare:
  - name: polar
    controller: {name: polar, k_rho: 0.2, k_alpha: 0.39, k_beta: -0.1}
  - name: lqr
    controller: {name: lqr_tracking, q: [0.98, 0.98, 0.98], r: [30.2, 30.2]}
experiment:
  trials: 200
  seed: 2018
  draws:
    # Wheel radii within about +-1 % (tyre wear, pressure), each wheel its own.
    plant.wheel_radius_scale_left: {dist: truncated_normal, mean: 1, std: 0.005, low: 0.985, high: 1.015}
    plant.wheel_radius_scale_right: {dist: truncated_normal, mean: 1, std: 0.005, low: 0.985, high: 1.015}
    # The contact points of the wheels: +-2 % of the 0.55 m track.
    plant.track_scale: {dist: truncated_normal, mean: 1, std: 0.01, low: 0.97, high: 1.03}
    # 0 to 2 control periods (0 to 20 ms) between the command and the motors.
    plant.latency_ticks: {dist: uniform_int, low: 0, high: 2}
    # The encoder the board reads the wheel speeds from.
    plant.encoder_counts_per_rev: {dist: choice, values: [512, 1024, 2048, 4096]}
