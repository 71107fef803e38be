#!/usr/bin/python3
"""The "external process" path of docs/writing-a-controller.md, end to end.

examples/hil_process/kanayama_board.py (a stand-in board in standard-library Python) plays the
board in controller_on_board; `trackbench run examples/hil_process/circle_kanayama_external.yaml`
against it must write the trajectory.csv of the same scenario run all simulated
(`--set hil.mode=off`, the built-in kanayama), byte for byte.

    /usr/bin/python3 tests/hil/external_process_test.py build/apps/trackbench .

Registered with ctest as hil.external_process (tests/hil/CMakeLists.txt). Every wait has a
timeout and the script is killed at the end whatever happens, so the test cannot hang. The
script listens on a port of the kernel's choosing (--port 0, read from what it prints), so the
test can run beside the other HIL tests and beside a board emulator on 47810.
"""
import csv, json, os, queue, signal, subprocess, sys, tempfile, threading, time, unittest

TRACKBENCH, SOURCE = (sys.argv[1:3] + [None, None])[:2]
SCRIPT = os.path.join(SOURCE or ".", "examples/hil_process/kanayama_board.py")
SCENARIO = os.path.join(SOURCE or ".", "examples/hil_process/circle_kanayama_external.yaml")


class Script:
    """The board script in its own process; its output is read line by line by a thread."""

    def __init__(self, *args):
        self.proc = subprocess.Popen(["/usr/bin/python3", SCRIPT, *args], stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        self.lines, self.output = queue.Queue(), []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for line in self.proc.stdout:
            self.output.append(line)
            self.lines.put(line)
        self.lines.put(None)  # end of output

    def wait_for_line(self, text, timeout_s):
        end = time.monotonic() + timeout_s
        while (left := end - time.monotonic()) > 0:
            try:
                line = self.lines.get(timeout=left)
            except queue.Empty:
                break
            if line is None:
                break
            if text in line:
                return line
        return ""

    def stop(self):
        """SIGTERM, then SIGKILL after 5 s. Returns the exit code."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
        try:
            code = self.proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = self.proc.wait(timeout=5)
        self.reader.join(timeout=5)  # the rest of its output (the summary line)
        self.proc.stdout.close()
        return code


def run(out, *sets):
    argv = [TRACKBENCH, "run", SCENARIO, "--out", out, "--quiet"]
    for s in sets:
        argv += ["--set", s]
    return subprocess.run(argv, capture_output=True, text=True, timeout=180)


def metric(path, key):
    with open(path) as f:
        return json.load(f).get(key)


def max_pose_difference(a, b):
    """The largest |x|, |y| difference [m] and |theta| difference [rad] between two logs."""
    with open(a) as fa, open(b) as fb:
        ra, rb = list(csv.DictReader(fa)), list(csv.DictReader(fb))
    if len(ra) != len(rb):
        return f"{len(ra)} rows against {len(rb)}"
    dp = max(max(abs(float(p[k]) - float(q[k])) for k in ("x", "y")) for p, q in zip(ra, rb))
    dth = max(abs(float(p["theta"]) - float(q["theta"])) for p, q in zip(ra, rb))
    return f"max position difference {dp:.3g} m, heading {dth:.3g} rad"


class ExternalProcessBoard(unittest.TestCase):
    def test_help(self):
        r = subprocess.run(["/usr/bin/python3", SCRIPT, "--help"], capture_output=True, text=True, timeout=30)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertIn("Template for another language", r.stdout)

    def test_run_against_the_script_is_the_all_simulated_kanayama_run_byte_for_byte(self):
        with tempfile.TemporaryDirectory(prefix="trackbench_hil_external_") as tmp:
            board = Script("--port", "0", "--duration", "300")  # --duration: a last safety net
            try:
                line = board.wait_for_line("listening on", 15)
                self.assertTrue(line, "the script did not start:\n" + "".join(board.output))
                port = line.strip().rsplit(":", 1)[1]
                hil_out, sim_out = os.path.join(tmp, "hil"), os.path.join(tmp, "sim")
                r = run(hil_out, "hil.board_port=" + port)
                self.assertEqual(r.returncode, 0, r.stdout + r.stderr + "".join(board.output))
                self.assertTrue(board.wait_for_line("ended: DISARM", 10), "".join(board.output))
                r = run(sim_out, "hil.mode=off")
                self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            finally:
                code = board.stop()
            self.assertEqual(code, 0, "SIGTERM is a clean exit:\n" + "".join(board.output))
            self.assertIn("1 sessions, 2000 states answered", "".join(board.output))
            metrics = os.path.join(hil_out, "metrics.json")
            self.assertEqual(metric(metrics, "hil_ticks"), 2000)
            # A stale tick holds the previous command: that run cannot be the simulated one.
            self.assertEqual(metric(metrics, "hil_stale_ticks"), 0)
            self.assertEqual(metric(metrics, "hil_faults"), 0)
            a, b = os.path.join(hil_out, "trajectory.csv"), os.path.join(sim_out, "trajectory.csv")
            with open(a, "rb") as fa, open(b, "rb") as fb:
                same = fa.read() == fb.read()
            self.assertTrue(same, "trajectory.csv differs: " + (max_pose_difference(a, b) if not same else ""))


if __name__ == "__main__":
    if not (TRACKBENCH and SOURCE):
        sys.exit("usage: external_process_test.py TRACKBENCH_EXE SOURCE_DIR")
    unittest.main(argv=sys.argv[:1], verbosity=2)
