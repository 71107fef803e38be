#!/usr/bin/python3
"""Experiment throughput and memory, measured in one run and printed (not asserted).

  1. trials/s of a Table I-like experiment (both controllers, Bullet) with 1 and 2 workers, and
     the scaling between them;
  2. the kinematic plant's speedup over Bullet on the same cells (when plant.model exists);
  3. the peak resident memory of `trackbench experiment` for 100 and 1,000 trials of a short run
     (memory must stay flat: cells are written as they finish, nothing is kept).

Usage: bench/experiments/experiment_bench.py TRACKBENCH [--trials N] [--duration S]
"""
import argparse
import os
import shutil
import subprocess
import tempfile
import time

SCENARIO = """
duration_s: {duration}
initial_pose: {{x: 1.0, y: 0.0, theta: 0.0}}
reference: {{type: circle, radius_m: 1.0, center: [0, 0], period_s: 200, direction: ccw}}
inner_loop: {{name: lqr_servo, q: 0.98, r: 30.2}}
compare:
  - {{name: polar, controller: {{name: polar, k_rho: 0.2, k_alpha: 0.39, k_beta: -0.1}}}}
  - {{name: lqr, controller: {{name: lqr_tracking, q: [0.98, 0.98, 0.98], r: [30.2, 30.2]}}}}
experiment:
  trials: {trials}
  seed: 1
  draws:
    initial_pose.y: {{dist: normal, mean: 0, std: 0.01}}
"""


def run(exe, path, out, jobs, extra=()):
    """Wall time and peak RSS [MiB] of one `trackbench experiment`."""
    shutil.rmtree(out, ignore_errors=True)
    start = time.perf_counter()
    proc = subprocess.Popen([exe, "experiment", path, "--out", out, "-j", str(jobs), "--quiet", "--no-stats", *extra])
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit("experiment failed: %s" % path)
    return wall, usage.ru_maxrss / 1024.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("trackbench")
    parser.add_argument("--trials", type=int, default=40)
    parser.add_argument("--duration", type=float, default=10.0)
    args = parser.parse_args()
    work = tempfile.mkdtemp(prefix="tb-experiment-bench-")
    try:
        path = os.path.join(work, "e.yaml")
        with open(path, "w") as f:
            f.write(SCENARIO.format(duration=args.duration, trials=args.trials))
        runs = 2 * args.trials
        w1, _ = run(args.trackbench, path, os.path.join(work, "j1"), 1)
        w2, _ = run(args.trackbench, path, os.path.join(work, "j2"), 2)
        print("Bullet, %d trials x 2 controllers of %g s: 1 worker %.2f s (%.2f trials/s), 2 workers %.2f s "
              "(%.2f trials/s): scaling %.2fx on %d cores" % (args.trials, args.duration, w1, args.trials / w1, w2,
                                                               args.trials / w2, w1 / w2, os.cpu_count()))
        same = open(os.path.join(work, "j1", "trials.csv"), "rb").read() == open(os.path.join(work, "j2", "trials.csv"), "rb").read()
        print("trials.csv identical for 1 and 2 workers: %s" % same)
        try:
            wk, _ = run(args.trackbench, path, os.path.join(work, "kin"), 1, ["--set", "plant.model=kinematic"])
            print("kinematic plant, 1 worker: %.2f s (%.2f trials/s): %.1fx the Bullet plant's speed" % (
                wk, args.trials / wk, w1 / wk))
        except SystemExit:
            print("kinematic plant: not available in this build (plant.model)")
        for trials in (100, 1000):
            fast = os.path.join(work, "fast%d.yaml" % trials)
            with open(fast, "w") as f:
                f.write(SCENARIO.format(duration=0.1, trials=trials))
            wall, rss = run(args.trackbench, fast, os.path.join(work, "fast%d" % trials), 2)
            print("%5d trials of 0.1 s (2 workers): %.2f s, peak memory %.1f MiB" % (trials, wall, rss))
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
