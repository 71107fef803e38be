# Motor identification, simulated (issue 10, docs/identification.md): 20 s of PRBS on both wheels,
# open loop (inner_loop none: the wheel command is the motor input u), on the kinematic plant
# (the motor models alone, no floor). trajectory.csv keeps u (ul, ur) and the measured wheel
# speeds (wl, wr) per tick, which is what `trackbench identify` reads:
#   build/apps/trackbench run scenarios/identification/excitation_prbs.yaml --out runs/exc
#   build/apps/trackbench identify runs/exc/trajectory.csv
# The two wheels get uncorrelated sequences (the right register starts elsewhere), so the robot
# jitters about its start; 5 rad/s is 0.3 m/s at the rim.
name: excitation_prbs
duration_s: 20
plant: {model: kinematic}
controller:
  name: excitation
  signal: prbs
  amplitude: [5, 5]
  offset: [0, 0]
  band_hz: 50     # switch every tick: flat to 44 Hz, well past the 14 Hz motor mode
  seed: 1
inner_loop: {name: none}
