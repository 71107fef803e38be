duration_s: 1
motor:
  G: [[0.9, 0.01], [0.0, 0.8]]
  H: [0.0, 0.1]
  C: [1, 0]
  D: 0
  Ts_s: 0.01
  max_torque_Nm: 1.5
control: {period_s: 0.01, max_wheel_speed_radps: 20}
physics: {substeps: 5, solver_iterations: 20, wheel_collision: urdf}
robot: {urdf: models/diffbot.urdf, caster_link: none}
