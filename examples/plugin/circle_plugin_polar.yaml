# The paper's circle (scenarios/paper/circle_polar.yaml) driven by the example plugin's polar
# law: byte for byte the built-in's run. The plugin is found next to this file (build it here, or
# give its path: trackbench run ... --set 'plugins=[path/to/polar_plugin.so]').
name: circle_plugin_polar
duration_s: 200
plugins: [polar_plugin.so]
initial_pose: {x: 1.0, y: 0.0, theta: 0.0}
reference: {type: circle, radius_m: 1.0, center: [0, 0], period_s: 200, direction: ccw, start_phase_rad: 0}
controller: {name: plugin_polar, k_rho: 0.2, k_alpha: 0.39, k_beta: -0.1}
inner_loop: {name: lqr_servo, q: 0.98, r: 30.2}
