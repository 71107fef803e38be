# Hardware in the loop, controller on the board: the paper's circle (the settings of
# scenarios/paper/circle_polar.yaml) with the polar law running on the board, which drives the
# simulated robot (Bullet, the paper's motor models and LQR wheel servos stay in the testbed).
# Each 10 ms tick the testbed sends STATE (t, pose, reference, v_r, omega_r, wheel speeds) and
# applies the WHEEL_COMMAND the board answers; the protocol is docs/hil-protocol.md.
#
# With the emulator (in a second terminal, before the run; it learns the testbed's port from the
# ARM and runs the same controller with the same gains):
#   build/hil/trackbench-board-emu --mode controller_on_board --port 47810 --controller polar
#   build/apps/trackbench run scenarios/hil/circle_polar_controller_on_board.yaml
# The emulator's default polar gains are eq 30's, as below. Faults on purpose, e.g.
#   build/hil/trackbench-board-emu --mode controller_on_board --loss 10 --jitter-ms 2 --seed 7
#   build/hil/trackbench-board-emu --mode controller_on_board --stop-after 20
# With the real board (NI myRIO running the LabVIEW side of docs/hil-protocol.md): set
# hil.board_address / board_port to the board's, and bind_address to this machine's address on
# the board's network (127.0.0.1 reaches nothing but this machine).
#
# If the board goes silent for hil.timeout_s (50 ms), the wheels get zero, the fault latches, the
# run stops at that tick and ends with status "fault" (exit code 3), outputs written.
name: circle_polar_controller_on_board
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
  # Runs on the board; named here for the record and for the all-simulated run
  # (--set hil.mode=off gives the same run without the board, bit for bit on loopback).
  name: polar
  k_rho: 0.2
  k_alpha: 0.39
  k_beta: -0.1
inner_loop:
  name: lqr_servo
  q: 0.98
  r: 30.2
hil:
  mode: controller_on_board
  board_address: 127.0.0.1
  board_port: 47810
  bind_address: 127.0.0.1
  timeout_s: 0.05        # 5 periods: the watchdog
  reply_timeout_s: 0.008 # leaves 2 ms of the period for the physics
  pacing: wall_clock     # a 200 s lap takes 200 s; `--set hil.pacing=none` runs as fast as the board answers
