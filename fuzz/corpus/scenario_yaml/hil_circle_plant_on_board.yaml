# Hardware in the loop, plant on the board: the testbed's polar law and LQR wheel servos drive the
# real robot (or the emulator's motor model) through the board, on the paper's circle. Each 10 ms
# tick the testbed sends WHEEL_COMMAND (the servos' motor inputs u, hil.plant_command) and reads
# the newest ENCODER (wheel speeds, counts and the board's odometry pose); docs/hil-protocol.md.
# trajectory.csv has the same columns as a simulated run, so
#   build/apps/trackbench run scenarios/paper/circle_polar.yaml --out runs/sim
#   build/apps/trackbench run scenarios/hil/circle_plant_on_board.yaml --out runs/real
# can be overlaid and compared (README, "Hardware in the loop").
#
# With the emulator (second terminal, before the run):
#   build/hil/trackbench-board-emu --mode plant_on_board --port 47810
#   build/apps/trackbench run scenarios/hil/circle_plant_on_board.yaml
# --no-odometry makes the board send no pose: the controller then runs on the testbed's dead
# reckoning from the encoder counts and the log leaves the pose columns blank.
# With the real robot: put it down at initial_pose (the board's odometry is placed there by its
# first reading), set hil.board_address / board_port to the board's and bind_address to this
# machine's address on the board's network. The board keeps its own 50 ms watchdog (set by ARM).
name: circle_plant_on_board
duration_s: 200
initial_pose: {x: 1.0, y: 0.0, theta: 0.0}
reference:
  type: circle
  radius_m: 1.0
  center: [0, 0]
  period_s: 200
  direction: ccw
  start_phase_rad: 0
controller:
  name: polar
  k_rho: 0.2
  k_alpha: 0.39
  k_beta: -0.1
inner_loop:
  name: lqr_servo
  q: 0.98
  r: 30.2
hil:
  mode: plant_on_board
  board_address: 127.0.0.1
  board_port: 47810
  bind_address: 127.0.0.1
  timeout_s: 0.05
  reply_timeout_s: 0.008
  pacing: wall_clock     # a real robot runs in real time
  plant_command: motor_inputs
