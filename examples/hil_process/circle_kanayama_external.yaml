# Hardware in the loop with the controller in an external process: the paper's circle (the
# settings of scenarios/paper/circle_polar.yaml, the first 20 s) tracked by Kanayama's law
# running in examples/hil_process/kanayama_board.py, a stand-in board in standard-library Python
# that speaks docs/hil-protocol.md. Bullet, the paper's motor models and the LQR wheel servos
# stay in the testbed; each tick it sends STATE and applies the WHEEL_COMMAND the script answers.
#
#   examples/hil_process/kanayama_board.py --port 47810 &
#   build/apps/trackbench run examples/hil_process/circle_kanayama_external.yaml --out runs/ext
#   build/apps/trackbench run examples/hil_process/circle_kanayama_external.yaml --out runs/sim \
#       --set hil.mode=off
#   cmp runs/ext/trajectory.csv runs/sim/trajectory.csv    # identical (tests/hil/external_process_test.py)
#
# See docs/writing-a-controller-hil-process.md.
name: circle_kanayama_external
duration_s: 20
initial_pose: {x: 1.0, y: 0.0, theta: 0.0}
reference:
  type: circle
  radius_m: 1.0
  center: [0, 0]
  period_s: 200
  direction: ccw
  start_phase_rad: 0
controller:
  # Runs in the script (its defaults are these gains, the built-in's); named here for the record
  # and for the all-simulated run with --set hil.mode=off.
  name: kanayama
  k_x: 1.0
  k_y: 64.0
  k_theta: 16.0
inner_loop:
  name: lqr_servo
  q: 0.98
  r: 30.2
hil:
  mode: controller_on_board
  board_address: 127.0.0.1
  board_port: 47810       # the script's default --port
  bind_address: 127.0.0.1
  pacing: none            # as fast as the script answers (about 2000 exchanges in a few seconds)
  # Generous on purpose: a tick whose answer comes after reply_timeout_s holds the previous
  # command, and that run is no longer the all-simulated one. Python answers in well under a
  # millisecond, but this machine can freeze for ~100 ms under load. With a real board and
  # pacing: wall_clock keep the defaults (timeout_s 0.05, reply_timeout_s 0.008).
  timeout_s: 1.0
  reply_timeout_s: 0.5
