# Motor identification with the wheels on the floor (issue 10, docs/identification.md): the
# excitation of excitation_prbs.yaml on the Bullet plant, so the measured wheel speed is the
# joint's, after the velocity motor's torque limit, the contacts and the robot's inertia. Compare
# what `trackbench identify` finds with the motor model alone:
#   build/apps/trackbench run scenarios/identification/excitation_bullet.yaml --out runs/exc_floor
#   build/apps/trackbench identify runs/exc_floor/trajectory.csv
# A gentle PRBS about an offset (the robot drives forward and the wheels never reverse), so the
# torque limit and slip stay out of the way unless asked for.
name: excitation_bullet
duration_s: 20
initial_pose: {x: 0.0, y: 0.0, theta: 0.0}
plant: {model: bullet}
controller:
  name: excitation
  signal: prbs
  amplitude: [2, 2]
  offset: [3, 3]
  band_hz: 50
  seed: 1
inner_loop: {name: none}
