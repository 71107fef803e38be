#!/usr/bin/python3
"""ctest: scripts/plot.py on a synthetic run and a synthetic comparison writes every file.

Usage: plot_script_test.py PLOT_PY WORK_DIR. Exit 77 (ctest SKIP_RETURN_CODE) only when
matplotlib or numpy is really missing for this interpreter.
"""
import json
import math
import os
import shutil
import subprocess
import sys

try:
    import matplotlib  # noqa: F401
    import numpy  # noqa: F401
except ImportError as e:
    print(f"SKIP: {e.name} is not installed for {sys.executable} (apt-get install python3-matplotlib)")
    sys.exit(77)

PLOT, WORK = sys.argv[1], sys.argv[2]
HEADER = "t,x,y,theta,x_ref,y_ref,theta_ref,v_cmd,omega_cmd,wl_cmd,wr_cmd,wl,wr,ul,ur,ex,ey,e_norm,e_heading"
STEMS = ["xy", "position_error", "heading_error", "wheels", "metrics"]


def write_run(path, offset, gain):
    """A robot converging onto a 1 m circle from `offset` metres outside it, 20 s at 10 ms."""
    os.makedirs(path, exist_ok=True)
    r, b, w = 0.06, 0.275, 2 * math.pi / 20.0
    rows, emax, ex_max, ey_max, sq = [], 0.0, 0.0, 0.0, 0.0
    for k in range(2001):
        t = k * 0.01
        a = w * t
        xr, yr, thr = math.sin(a), 1 - math.cos(a), a
        rad = 1 + offset * math.exp(-gain * t)
        x, y, th = rad * math.sin(a), 1 - rad * math.cos(a), a - 0.2 * math.exp(-gain * t)
        v, om = w * 1.0, w
        wl_c, wr_c = (v - b * om) / r, (v + b * om) / r
        wl, wr = wl_c * (1 - math.exp(-5 * t)), wr_c * (1 - math.exp(-5 * t))
        ex, ey = xr - x, yr - y
        en = math.hypot(ex, ey)
        emax, ex_max, ey_max, sq = max(emax, en), max(ex_max, abs(ex)), max(ey_max, abs(ey)), sq + en * en
        rows.append([t, x, y, th, xr, yr, thr, v, om, wl_c, wr_c, wl, wr, wl_c * 1.1, wr_c * 1.1, ex, ey, en, thr - th])
    with open(os.path.join(path, "trajectory.csv"), "w") as f:
        f.write(HEADER + "\n")
        for row in rows:
            f.write(",".join(f"{v:.9g}" for v in row) + "\n")
    metrics = {"max_error_norm_m": emax, "rms_error_m": math.sqrt(sq / len(rows)), "max_abs_ex_m": ex_max,
               "max_abs_ey_m": ey_max, "max_abs_ex_pct": 100 * ex_max, "max_abs_ey_pct": 100 * ey_max,
               "axis_max_norm_m": emax, "max_heading_error_rad": 0.2, "control_effort": 12.5}
    with open(os.path.join(path, "metrics.json"), "w") as f:
        json.dump(metrics, f)
    return metrics


def run_plot(*args):
    p = subprocess.run([sys.executable, PLOT, *args], capture_output=True, text=True)
    if p.returncode != 0:
        print(p.stdout, p.stderr)
    return p


def expect_files(out, stems):
    bad = []
    for s in stems:
        for ext, magic in (("png", b"\x89PNG"), ("svg", b"<?xml")):
            path = os.path.join(out, f"{s}.{ext}")
            if not os.path.isfile(path) or os.path.getsize(path) < 1000:
                bad.append(path + " (missing or tiny)")
            else:
                with open(path, "rb") as f:
                    if f.read(len(magic)) != magic:
                        bad.append(path + " (not a " + ext + ")")
    return bad


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    failures = []

    # One run, default output folder RUN/plots.
    run = os.path.join(WORK, "single_run")
    write_run(run, 0.15, 0.5)
    if run_plot(run).returncode != 0:
        failures.append("single run: plot.py failed")
    failures += expect_files(os.path.join(run, "plots"), STEMS)

    # A comparison folder with the paper's values.
    comp = os.path.join(WORK, "comparison")
    runs = []
    for name, off, gain in (("polar", 0.2, 0.3), ("lqr", 0.15, 0.6)):
        runs.append({"name": name, "dir": name, "metrics": write_run(os.path.join(comp, name), off, gain)})
    keys = list(runs[0]["metrics"])
    with open(os.path.join(comp, "comparison.csv"), "w") as f:
        f.write("name," + ",".join(keys) + "\n")
        for r in runs:
            f.write(r["name"] + "," + ",".join(f"{r['metrics'][k]:.6g}" for k in keys) + "\n")
    paper = {"polar": {"axis_max_norm_m": 0.198, "max_abs_ex_pct": 15.08, "max_abs_ey_pct": 12.76},
             "lqr": {"axis_max_norm_m": 0.144, "max_abs_ex_pct": 7.56, "max_abs_ey_pct": 12.24}}
    with open(os.path.join(comp, "comparison.json"), "w") as f:
        json.dump({"runs": runs, "paper_reference": paper}, f)
    out = os.path.join(WORK, "comparison_plots")
    if run_plot(comp, "--out", out).returncode != 0:
        failures.append("comparison: plot.py failed")
    failures += expect_files(out, STEMS)

    # Several run folders at once, and a clean error for a folder that does not exist.
    if run_plot(os.path.join(comp, "polar"), os.path.join(comp, "lqr"), "--out", os.path.join(WORK, "two")).returncode:
        failures.append("two runs: plot.py failed")
    failures += expect_files(os.path.join(WORK, "two"), STEMS)
    p = run_plot(os.path.join(WORK, "nope"))
    if p.returncode == 0 or "no such folder" not in p.stderr or "Traceback" in p.stderr:
        failures.append("a missing folder should give one clear line, got: " + p.stderr.strip())

    for f in failures:
        print("FAIL:", f)
    print("plot script:", "OK" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
