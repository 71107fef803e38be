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


def write_run(path, offset, gain, radius=1.0):
    """A robot converging onto a circle of `radius` metres from `offset` metres outside it, 20 s
    at 10 ms."""
    os.makedirs(path, exist_ok=True)
    r, b, w = 0.06, 0.275, 2 * math.pi / 20.0
    rows, emax, ex_max, ey_max, sq = [], 0.0, 0.0, 0.0, 0.0
    for k in range(2001):
        t = k * 0.01
        a = w * t
        xr, yr, thr = radius * math.sin(a), radius * (1 - math.cos(a)), a
        rad = radius + offset * math.exp(-gain * t)
        x, y, th = rad * math.sin(a), radius - rad * math.cos(a), a - 0.2 * math.exp(-gain * t)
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
               "axis_max_norm_m": emax, "max_heading_error_rad": 0.2, "control_effort": 12.5,
               # The whole run's twins (the paper's Table I reads these).
               "run_axis_max_norm_m": emax, "run_max_abs_ex_pct": 100 * ex_max, "run_max_abs_ey_pct": 100 * ey_max}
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


def load_plot_module():
    sys.path.insert(0, os.path.dirname(os.path.abspath(PLOT)))
    import plot  # noqa: E402  (scripts/plot.py, as a notebook would import it)
    return plot


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def check_radius_sweep():
    """A sweep of the circle's radius (0.5, 1, 1.5 m): xy shows the three references, each where
    its runs are, not only the first run's."""
    bad = []
    comp = os.path.join(WORK, "radius_sweep")
    runs = []
    radii = (0.5, 1.0, 1.5)
    for radius in radii:
        name = f"polar@{radius:g}"
        runs.append({"name": name, "dir": name, "metrics": write_run(os.path.join(comp, name), 0.1, 0.4, radius)})
    with open(os.path.join(comp, "comparison.json"), "w") as f:
        json.dump({"name": "circle_radius", "description": "", "runs": runs}, f)
    with open(os.path.join(comp, "sweep.csv"), "w") as f:
        keys = list(runs[0]["metrics"])
        f.write("run,reference.radius_m," + ",".join(keys) + "\n")
        for radius, r in zip(radii, runs):
            f.write(f"polar,{radius:g}," + ",".join(f"{r['metrics'][k]:.6g}" for k in keys) + "\n")
    out = os.path.join(WORK, "radius_sweep_plots")
    if run_plot(comp, "--out", out).returncode != 0:
        return ["radius sweep: plot.py failed"]
    bad += expect_files(out, STEMS + ["sweep"])
    # In the SVG: a legend entry per reference, and the title from the comparison's name.
    with open(os.path.join(out, "xy.svg")) as f:
        svg = f.read()
    for radius in radii:
        if f"reference of polar@{radius:g}" not in svg:
            bad.append(f"radius sweep: xy.svg has no reference of polar@{radius:g}")
    if "circle_radius" not in svg or "Table I" in svg:
        bad.append("radius sweep: xy.svg is not titled after the comparison (circle_radius)")
    # In the figure: three dashed lines whose tops are at y = 2 r (the circles' highest points).
    plot = load_plot_module()
    _, np = plot.load_matplotlib()
    fig = plot.xy_figure(plot.load_inputs([comp], np)[0], "circle_radius")
    dashed = [ln for ln in fig.axes[0].lines if ln.get_linestyle() == "--"]
    tops = sorted(round(float(np.max(ln.get_ydata())), 3) for ln in dashed)
    if tops != [1.0, 2.0, 3.0]:
        bad.append(f"radius sweep: reference lines reach y = {tops}, expected [1.0, 2.0, 3.0]")
    # The same reference twice is drawn once.
    same = plot.load_inputs([os.path.join(comp, "polar@1"), os.path.join(comp, "polar@1")], np)[0]
    if len(plot.distinct_references(same, np)) != 1:
        bad.append("two runs of one reference: not deduplicated")
    return bad


def check_many_runs():
    """Eight runs: wheels stays one fixed size (six runs overlaid per page, so two pages) and the
    metrics panels form a grid instead of a strip; the functions return figures."""
    bad = []
    comp = os.path.join(WORK, "eight_runs")
    runs = []
    for i in range(8):
        name = f"controller_{i}"
        runs.append({"name": name, "dir": name, "metrics": write_run(os.path.join(comp, name), 0.05 + 0.02 * i, 0.5)})
    with open(os.path.join(comp, "comparison.json"), "w") as f:
        json.dump({"name": "eight", "runs": runs}, f)
    out = os.path.join(WORK, "eight_runs_plots")
    if run_plot(comp, "--out", out).returncode != 0:
        return ["eight runs: plot.py failed"]
    bad += expect_files(out, STEMS + ["wheels_2"])
    one = png_size(os.path.join(WORK, "single_run", "plots", "wheels.png"))
    for page in ("wheels.png", "wheels_2.png"):
        if png_size(os.path.join(out, page)) != one:
            bad.append(f"eight runs: {page} is {png_size(os.path.join(out, page))}, one run's is {one}")
    plot = load_plot_module()
    _, np = plot.load_matplotlib()
    fig = plot.metrics_figure(plot.load_inputs([comp], np)[0], None, "eight")
    visible = [ax for ax in fig.axes if ax.get_visible()]
    rows = len({round(ax.get_position().y0, 3) for ax in visible})
    w, h = fig.get_size_inches()
    if len(visible) != 6 or rows < 2 or w > 16.5:
        bad.append(f"eight runs: metrics has {len(visible)} panels in {rows} row(s), {w:.1f} x {h:.1f} in")
    if any("Table I" in ax.get_title() for ax in visible):
        bad.append("eight runs (no paper values): a panel is titled Table I")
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
    paper = {"polar": {"run_axis_max_norm_m": 0.198, "run_max_abs_ex_pct": 15.08, "run_max_abs_ey_pct": 12.76},
             "lqr": {"run_axis_max_norm_m": 0.144, "run_max_abs_ex_pct": 7.56, "run_max_abs_ey_pct": 12.24}}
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

    failures += check_radius_sweep()
    failures += check_many_runs()

    for f in failures:
        print("FAIL:", f)
    print("plot script:", "OK" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
