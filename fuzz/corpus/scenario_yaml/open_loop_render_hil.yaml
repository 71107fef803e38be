duration_s: 0.5
controller: {name: open_loop, mode: wheel_speeds, schedule: [[0, 1, 1], [0.2, 2, -2]], ramp_s: 0.1}
render: {enabled: false, width: 64, height: 48, camera: fixed, camera_position: [1, 1, 1]}
hil: {enabled: false}
compare:
  - {name: a, controller: {name: open_loop}}
  - {name: b, controller: {name: polar, k_rho: 0.3}}
paper_reference: {a: {e_max_m: 0.2}}
