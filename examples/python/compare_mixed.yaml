# The built-in polar law beside its Python port (polar.py) on the paper's circle, one compare file:
#   build/apps/trackbench compare examples/python/compare_mixed.yaml --out runs/mixed
#   build/apps/trackbench compare examples/python/compare_mixed.yaml --sweep py.controller.k_rho=0.1,0.3
name: compare_mixed
plugins: [polar.py]
duration_s: 200
initial_pose: {x: 1.0, y: 0.0, theta: 0.0}
reference: {type: circle, radius_m: 1.0, center: [0, 0], period_s: 200, direction: ccw, start_phase_rad: 0}
inner_loop: {name: lqr_servo, q: 0.98, r: 30.2}
compare:
  - name: builtin
    controller: {name: polar, k_rho: 0.2, k_alpha: 0.39, k_beta: -0.1}
  - name: py
    controller: {name: py_polar, k_rho: 0.2, k_alpha: 0.39, k_beta: -0.1}
