name: fuzz_seed
seed: 3
duration_s: 2
plant: {model: kinematic, wheel_radius_scale_left: 1.02, latency_ticks: 2, encoder_counts_per_rev: 2048, odometry: true}
noise: {pose_xy_std_m: 0.01, pose_theta_std_rad: 0.01, wheel_speed_std_radps: 0.1}
disturbance: {push_start_s: 0.5, push_duration_s: 0.2, push_force_N: [10, 0]}
metrics: {window_start_s: 1, settle_threshold_m: 0.1}
reference: {type: waypoints, points: [[1, 0], [0, 1], [-1, 0]], period_s: 20}
controller: {name: pure_pursuit, lookahead_s: 1.5}
inner_loop: {name: pi, kp: -0.5, ki: 5}
output: {trajectory: false}
