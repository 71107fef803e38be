# Motor identification on the board (issue 10, docs/identification.md): the PRBS of
# excitation_prbs.yaml sent as motor inputs to the board in hardware-in-the-loop plant_on_board
# mode; the board runs its motors (the emulator: the paper's model) and answers with the wheel
# speeds, which trajectory.csv logs beside the inputs. scripts/identify_board runs this and
# `trackbench identify` in one go.
#
# With the emulator (second terminal, before the run):
#   build/hil/trackbench-board-emu --mode plant_on_board --port 47810
#   build/apps/trackbench run scenarios/identification/excitation_plant_on_board.yaml --out runs/exc_board
#   build/apps/trackbench identify runs/exc_board/trajectory.csv
# With a real robot: put it on blocks (wheels free) or lower the amplitude and add an offset so
# it drives slowly forward, and set hil.board_address / board_port / bind_address to your
# network's (docs/hil-protocol.md). The identified delay (one tick with the emulator: its encoder
# reading answers a command with the speed before it) is reported and left out of the model.
name: excitation_plant_on_board
duration_s: 20
controller:
  name: excitation
  signal: prbs
  amplitude: [5, 5]
  offset: [0, 0]
  band_hz: 50
  seed: 1
inner_loop: {name: none}
hil:
  mode: plant_on_board
  board_address: 127.0.0.1
  board_port: 47810
  bind_address: 127.0.0.1
  timeout_s: 0.05
  reply_timeout_s: 0.008
  pacing: wall_clock     # the board runs in real time
  plant_command: motor_inputs
