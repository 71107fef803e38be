#!/usr/bin/env python3
"""The cost of a controller written in Python, measured in one run (not a timed test).

Runs the paper's Table I polar run (scenarios/paper/circle_polar.yaml, 200 s, 20000 control ticks,
default physics) with the built-in `polar` and with its Python port (examples/python/polar.py,
`py_polar`), alternately, and prints for each the best wall time of --repeats runs and ticks/s,
then the ratio and the per-tick cost of the Python call ((python - builtin) / ticks), and the
cost of the bare Python step() alone (the port called on one Observation, without the run).
Floor (issue 8): the Python run takes at most 1.3x the built-in's wall time.

    cmake --build build --target bench-python     # or:
    PYTHONPATH=build/python /usr/bin/python3 bench/python/controller_bench.py [--repeats N]
"""
import argparse
import importlib.util
import pathlib
import time

import trackbench as tb

ROOT = pathlib.Path(__file__).resolve().parents[2]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3, help="runs of each; the best is reported (default 3)")
    ap.add_argument("--duration", type=float, default=200.0, help="simulated seconds (default 200, Table I)")
    args = ap.parse_args()
    over = {"duration_s": args.duration}
    builtin = tb.load_scenario(str(ROOT / "scenarios/paper/circle_polar.yaml"), overrides=over)
    python = tb.load_scenario(str(ROOT / "examples/python/circle_py_polar.yaml"), overrides=over)
    best = {"builtin polar": float("inf"), "python py_polar": float("inf")}
    for _ in range(args.repeats):
        for name, sc in (("builtin polar", builtin), ("python py_polar", python)):
            r = tb.run(sc, log=False)
            assert r.status == "completed", r.message
            best[name] = min(best[name], r.wall_time_s)  # the loop's own time, as metrics.json
    ticks = builtin.ticks
    print(f"Table I polar run: {args.duration:g} s, {ticks} control ticks, best of {args.repeats}")
    for name, wall in best.items():
        print(f"  {name:16s} {wall:8.3f} s wall  {ticks / wall:10.0f} ticks/s")
    b, p = best["builtin polar"], best["python py_polar"]
    ratio = p / b
    print(f"  ratio python / builtin: {ratio:.3f}  (floor: <= 1.3) {'OK' if ratio <= 1.3 else 'ABOVE THE FLOOR'}")
    print(f"  Python controller call: {1e6 * (p - b) / ticks:.2f} us per tick (run difference)")

    spec = importlib.util.spec_from_file_location("bench_polar", ROOT / "examples/python/polar.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    ctl = module.PyPolar(python.controller.params, tb.ControllerSetup())
    obs = tb.Simulation(builtin).observation
    obs.pose = tb.Pose2(0.9, 0.1, 0.2)
    n = 100000
    start = time.perf_counter()
    for _ in range(n):
        ctl.step(obs)
    print(f"  of which the Python step() alone: {1e6 * (time.perf_counter() - start) / n:.2f} us per call")


if __name__ == "__main__":
    main()
