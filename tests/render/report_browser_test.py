#!/usr/bin/python3
"""ctest: report.html of Table I (trackbench compare --frames) and of an experiment, opened in
headless Chromium: no console message, and a screenshot that shows the table, the plots and
the run pictures. The page must also be self-contained (every src a data: URI, no script).

Usage: report_browser_test.py TRACKBENCH_EXE SOURCE_DIR WORK_DIR. Exit 77 (ctest
SKIP_RETURN_CODE) only when chromium, jinja2 or matplotlib is really missing.
"""
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

EXE, SOURCE, WORK = (os.path.abspath(a) for a in sys.argv[1:4])
CHROMIUM = shutil.which("chromium")
try:
    import jinja2  # noqa: F401
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image
    import numpy as np
except ImportError as e:
    print(f"SKIP: {e.name} is not installed for {sys.executable} (scripts/setup installs it)")
    sys.exit(77)
if CHROMIUM is None:
    print("SKIP: chromium is not installed (scripts/setup installs it)")
    sys.exit(77)

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)
    return ok


def run(args, **kw):
    p = subprocess.run(args, capture_output=True, text=True, **kw)
    if p.returncode != 0:
        print(" ".join(args), "->", p.returncode, p.stdout[-2000:], p.stderr[-2000:])
    return p


def browse(page, shot, height):
    """Loads the page in headless Chromium, takes a 1280 px wide screenshot; returns the
    console messages (Chromium logs each as INFO:CONSOLE with --enable-logging=stderr)."""
    profile = os.path.join(WORK, "chromium-profile")
    p = subprocess.run([CHROMIUM, "--headless", "--disable-gpu", "--no-sandbox", "--hide-scrollbars",
                        "--enable-logging=stderr", "--log-level=0", f"--user-data-dir={profile}",
                        "--run-all-compositor-stages-before-draw", "--virtual-time-budget=5000",
                        f"--window-size=1280,{height}", f"--screenshot={shot}", "file://" + os.path.abspath(page)],
                       capture_output=True, text=True, timeout=180, cwd=WORK)
    check(os.path.isfile(shot), f"no screenshot of {page}: {p.stderr[-1500:]}")
    return [line for line in p.stderr.splitlines() if ":CONSOLE" in line]


def load_rgb(path):
    img = matplotlib.image.imread(path)  # float 0-1, RGBA
    return np.round(img[:, :, :3] * 255).astype(int)


def count_colour(img, rgb, tol=6):
    return int(np.sum(np.all(np.abs(img - np.array(rgb)) <= tol, axis=2)))


def self_contained(html, name):
    srcs = re.findall(r'\ssrc="([^"]*)"', html)
    check(all(s.startswith("data:") for s in srcs), f"{name}: a src that is not a data: URI")
    check("<script" not in html.lower(), f"{name}: has a script")
    check(not re.search(r'(href|src)="(https?:)?//', html), f"{name}: links outside the file")
    check("<link " not in html.lower(), f"{name}: loads a stylesheet")


def apng_frames(uri):
    """The animated PNG of a data: URI: (frames declared in acTL, frames whose data inflates to
    a full image)."""
    import base64
    data = base64.b64decode(uri.split(",", 1)[1])
    pos, declared, good, size = 8, None, 0, None
    while pos < len(data):
        (n,) = struct.unpack(">I", data[pos:pos + 4])
        kind, body = data[pos + 4:pos + 8], data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h = struct.unpack(">II", body[:8])
            size = h * (1 + 3 * w)  # RGB rows, each with its filter byte
        elif kind == b"acTL":
            declared = struct.unpack(">I", body[:4])[0]
        elif kind in (b"IDAT", b"fdAT"):
            good += len(zlib.decompress(body if kind == b"IDAT" else body[4:])) == size
        pos += 12 + n
    return declared, good


def table1_report():
    out = os.path.join(WORK, "table1")
    # Table I's file with a 6 s run written into it: the paper's figures are shown beside a run of
    # the file's own setup only (a --set duration_s would drop them).
    with open(os.path.join(SOURCE, "scenarios/paper/table1.yaml")) as f:
        text = f.read().replace("duration_s: 200\n", "duration_s: 6\n", 1)
    short = os.path.join(WORK, "table1_short.yaml")
    with open(short, "w") as f:
        f.write(text)
    p = run([EXE, "compare", short, "--out", out, "-q", "--frames", "-j", "2", "--set", "render.every_s=0.5"])
    if not check(p.returncode == 0, "trackbench compare table1 failed"):
        return
    page = os.path.join(out, "report.html")
    if not check(os.path.isfile(page), "compare wrote no report.html"):
        return
    html = open(page, encoding="utf-8").read()
    self_contained(html, "table1 report")
    # The comparison table with the paper's values (Table I: 0.198 and 0.144 m).
    check("polar (paper)" in html and "0.198" in html and "0.144" in html, "table1: no paper values in the table")
    check(html.count("<svg") >= 5, f"table1: {html.count('<svg')} inline SVG plots, expected 5")
    check(html.count('class="trajectory"') == 2, "table1: not one trajectory.png per run")
    anims = re.findall(r'class="animation"[^>]*src="([^"]+)"|src="([^"]+)"[^>]*class="animation"', html)
    uris = [a or b for a, b in anims]
    check(len(uris) == 2, f"table1: {len(uris)} frame animations, expected 2")
    for uri in uris:
        declared, good = apng_frames(uri)
        check(declared == 13 and good == 13, f"table1: animation has {declared} frames declared, {good} good; 13 "
                                             "expected (6 s at 0.5 s, from t = 0)")
    shot = os.path.join(WORK, "table1.png")
    console = browse(page, shot, 6000)
    check(not console, "table1: console messages: " + "; ".join(console))
    if os.path.isfile(shot):
        img = load_rgb(shot)
        # The table header (#1f4e79) and the paper's cells (#f3efe2), at the top of the page.
        check(count_colour(img[:1500], (31, 78, 121)) > 3000, "table1 screenshot: no table header")
        check(count_colour(img[:1500], (243, 239, 226)) > 1000, "table1 screenshot: no paper cells")
        # Plot lines in matplotlib's first two colours (C0 #1f77b4, C1 #ff7f0e).
        check(count_colour(img, (31, 119, 180), 10) > 2000, "table1 screenshot: no C0 plot lines")
        check(count_colour(img, (255, 127, 14), 10) > 2000, "table1 screenshot: no C1 plot lines")
        # trajectory.png and the frames: the renderer's ground (245, 245, 240) in large areas.
        check(count_colour(img, (245, 245, 240), 2) > 200000, "table1 screenshot: no rendered pictures")


def experiment_report():
    d = os.path.join(WORK, "experiment")
    os.makedirs(d, exist_ok=True)
    scenario = os.path.join(d, "e.yaml")
    with open(scenario, "w") as f:
        f.write("duration_s: 2\n"
                "initial_pose: {x: 1.0, y: 0.0, theta: 0.0}\n"
                "reference: {type: circle, radius_m: 1.0, center: [0, 0], period_s: 50, direction: ccw}\n"
                "inner_loop: {name: lqr_servo, q: 0.98, r: 30.2}\n"
                "render: {enabled: true, every_s: 1.0}\n"
                "compare:\n"
                "  - {name: polar, controller: {name: polar}}\n"
                "  - {name: kanayama, controller: {name: kanayama}}\n"
                "experiment:\n"
                "  trials: 6\n"
                "  seed: 5\n"
                "  keep_logs: all\n"
                "  draws:\n"
                "    initial_pose.y: {dist: normal, mean: 0, std: 0.05}\n")
    out = os.path.join(d, "out")
    p = run([EXE, "experiment", scenario, "--out", out, "-q", "-j", "2"])
    if not check(p.returncode == 0, "trackbench experiment failed"):
        return
    page = os.path.join(out, "report.html")
    if not check(os.path.isfile(page), "experiment wrote no report.html"):
        return
    html = open(page, encoding="utf-8").read()
    self_contained(html, "experiment report")
    check("Paired comparison" in html and "Summary of the headline metrics" in html, "experiment: no statistics")
    check(html.count("<svg") >= 3, f"experiment: {html.count('<svg')} inline SVG plots")
    kept = html.count('class="trajectory"')
    check(kept == 12, f"experiment: {kept} kept runs' trajectory.png, expected 12 (6 trials x 2 entries)")
    shot = os.path.join(WORK, "experiment.png")
    console = browse(page, shot, 5000)
    check(not console, "experiment: console messages: " + "; ".join(console))
    if os.path.isfile(shot):
        img = load_rgb(shot)
        check(count_colour(img[:2000], (31, 78, 121)) > 3000, "experiment screenshot: no table header")
        # Box plots' medians (C1 orange) and the ECDF and scatter plots' C0 blue.
        plot_pixels = count_colour(img, (31, 119, 180), 10) + count_colour(img, (255, 127, 14), 10)
        check(plot_pixels > 300, f"experiment screenshot: {plot_pixels} plot pixels, no plots")


def console_check_catches_errors():
    """The control: the console check sees a page's error (else a silent browser would pass)."""
    page = os.path.join(WORK, "bad.html")
    with open(page, "w") as f:
        f.write("<!DOCTYPE html><html><body><p>x</p><script>console.error('report-test-error')</script></body></html>")
    console = browse(page, os.path.join(WORK, "bad.png"), 300)
    check(any("report-test-error" in c for c in console), "the console check does not see console.error")


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    console_check_catches_errors()
    table1_report()
    experiment_report()
    print("report pages:", "OK" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
