"""Every JSON file trackbench writes parses with a strict parser (no NaN, Infinity or -Infinity,
which Python's json module accepts by default and no other parser does), on every shipped
scenario, run for 2 s as it ships: metrics.json, comparison.json, experiment.json,
summary.json, identification.json.

Usage: strict_json_test.py TRACKBENCH SOURCE_DIR WORK_DIR
The hardware-in-the-loop scenarios (scenarios/hil/, *_on_board.yaml) need a board and are left out here; their
metrics.json is written by the same writer (tests/hil run them against the emulator)."""
import glob
import json
import os
import shutil
import subprocess
import sys

EXE, SOURCE, WORK = (os.path.abspath(a) for a in sys.argv[1:4])


def refuse(name):
    raise ValueError("non-standard JSON constant " + name)


def strict(path):
    with open(path) as f:
        json.loads(f.read(), parse_constant=refuse)


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    failures, checked = [], 0
    for scenario in sorted(glob.glob(os.path.join(SOURCE, "scenarios", "**", "*.yaml"), recursive=True)):
        rel = os.path.relpath(scenario, SOURCE)
        if rel.startswith("scenarios/hil/") or "on_board" in rel or "/routes/" in rel:
            continue  # a board's scenario (hil.mode), or a route's data file
        out = os.path.join(WORK, rel.replace("/", "_")[:-5])
        with open(scenario) as f:
            text = f.read()
        if "\nexperiment:" in text:
            cmd = [EXE, "experiment", scenario, "-q", "--no-report", "--set", "duration_s=2", "--set",
                   "experiment.trials=3", "--out", out]
        elif "\ncompare:" in text:
            cmd = [EXE, "compare", scenario, "-q", "--no-plots", "--no-report", "--set", "duration_s=2", "--out", out]
        else:
            cmd = [EXE, "run", scenario, "-q", "--set", "duration_s=2", "--out", out]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            failures.append("%s: exit %d: %s" % (rel, p.returncode, p.stderr.strip()))
            continue
        if rel.startswith("scenarios/identification/"):
            q = subprocess.run([EXE, "identify", os.path.join(out, "trajectory.csv"), "--no-plot", "-q", "--out",
                                os.path.join(out, "identification")], capture_output=True, text=True)
            if q.returncode != 0:
                failures.append("%s: identify: exit %d: %s" % (rel, q.returncode, q.stderr.strip()))
        for path in sorted(glob.glob(os.path.join(out, "**", "*.json"), recursive=True)):
            try:
                strict(path)
                checked += 1
            except ValueError as e:
                failures.append("%s: %s" % (os.path.relpath(path, WORK), e))
    if checked < 20:
        failures.append("only %d JSON files checked" % checked)
    for f in failures:
        print("FAIL:", f)
    print("strict JSON: %d files, %s" % (checked, "OK" if not failures else "%d failure(s)" % len(failures)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
