#!/usr/bin/python3
"""report.html of a trackbench comparison or experiment folder: one self-contained page.

    report.py DIR [--out FILE]

A comparison folder (comparison.json, its run folders, plots/) gets the comparison table (the
paper's values beside ours where comparison.json has them), the plots, and per run its
trajectory.png and its frames (run.mp4 as a video when there is one, else the frames as an
animated PNG). An experiment folder (experiment.json, summary.json, paired.csv,
sensitivity.csv, plots/) gets the summary of the headline metrics, the paired comparison with
its verdicts, the sensitivity table, the plots and the trajectory.png of the runs it kept.

Everything is inside the one file: plots as inline SVG, pictures and videos as data: URIs, no
script at all, so it reads offline and can be mailed. Written from scripts/report.html.j2
(jinja2, autoescaped). Needs /usr/bin/python3 with python3-jinja2.
"""
import argparse
import base64
import csv
import glob
import json
import math
import os
import re
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
INSTALL_HINT = "apt-get install python3-jinja2"
# Metrics shown first in the tables, when present: Table I's, then the error summaries.
FIRST = ["run_axis_max_norm_m", "run_max_abs_ex_pct", "run_max_abs_ey_pct", "max_error_norm_m", "rms_error_m",
         "max_heading_error_rad", "max_cross_track_m", "control_effort", "window_start_s"]
HEADLINE = ["max_error_norm_m", "rms_error_m", "axis_max_norm_m", "max_heading_error_rad", "control_effort"]
MAX_ANIMATION_FRAMES = 120   # frames of the animated PNG: every k-th frame beyond that
MAX_VIDEO_BYTES = 40 << 20   # a larger run.mp4 is linked, not embedded
MAX_KEPT_RUNS = 24           # trajectory.png of an experiment's kept runs


def fail(msg):
    raise SystemExit(f"report.py: {msg}")


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except json.JSONDecodeError as e:
        fail(f"{path}:{e.lineno}: not valid JSON: {e.msg}")


def data_uri(path, mime):
    with open(path, "rb") as f:
        return f"data:{mime};base64," + base64.b64encode(f.read()).decode("ascii")


def fmt(v):
    """A table cell: 4 significant digits, empty for a missing value, n/a for NaN/null."""
    if v is None:
        return "n/a"
    if isinstance(v, str):
        return v
    if isinstance(v, float) and not math.isfinite(v):
        return "n/a"
    return f"{v:.4g}"


# ---- inline SVG --------------------------------------------------------------------------------

_ID = re.compile(r'\bid="([^"]+)"')


def inline_svg(path, prefix):
    """The <svg> element of a matplotlib SVG file, its ids prefixed so that several figures in
    one page do not share (and overwrite) each other's clip paths and glyphs."""
    with open(path, encoding="utf-8") as f:
        text = f.read()
    start = text.find("<svg")
    if start < 0:
        return None
    text = text[start:]
    m = re.match(r'<svg[^>]*\swidth="([0-9.]+)pt"', text)
    wide = bool(m) and float(m.group(1)) > 620  # a figure wider than 8.6 in gets the page's width
    ids = set(_ID.findall(text))
    if ids:
        pattern = re.compile(r'(id="|href="#|url\(#)(' + "|".join(re.escape(i) for i in sorted(ids, key=len,
                                                                                              reverse=True)) + r')(["\)])')
        text = pattern.sub(lambda m: f"{m.group(1)}{prefix}{m.group(2)}{m.group(3)}", text)
    # Scale to the page's width, keep the aspect ratio.
    text = re.sub(r'<svg([^>]*?)\swidth="[^"]*"\s+height="[^"]*"', r'<svg\1 class="plot"', text, count=1)
    return text, wide


def plots_of(folder, order):
    """Inline SVGs of folder/plots/*.svg: the stems in `order` first, then the rest by name."""
    files = sorted(glob.glob(os.path.join(folder, "plots", "*.svg")))
    stems = [os.path.splitext(os.path.basename(f))[0] for f in files]
    ranked = sorted(range(len(files)), key=lambda i: (order.index(stems[i]) if stems[i] in order else len(order),
                                                      stems[i]))
    out = []
    for n, i in enumerate(ranked):
        svg = inline_svg(files[i], f"p{n}_")
        if svg:
            out.append({"name": stems[i], "svg": svg[0], "wide": svg[1]})
    return out


# ---- frames as an animated PNG -----------------------------------------------------------------

def _chunks(data):
    pos = 8
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        yield kind, data[pos + 8:pos + 8 + length]
        pos += 12 + length


def _chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)


def animated_png(frame_files, delay_s):
    """One APNG of the frames (all the same size and format, as the renderer writes them):
    the first frame's IHDR, an acTL, then per frame an fcTL and its image data (IDAT for the
    first, fdAT after). Browsers play it in an <img>, no script needed."""
    frames = []
    for path in frame_files:
        with open(path, "rb") as f:
            data = f.read()
        if data[:8] != b"\x89PNG\r\n\x1a\n":
            fail(f"{path}: not a PNG")
        ihdr = None
        idat = []
        for kind, body in _chunks(data):
            if kind == b"IHDR":
                ihdr = body
            elif kind == b"IDAT":
                idat.append(body)
        frames.append((ihdr, b"".join(idat)))
    if not frames:
        return None
    ihdr = frames[0][0]
    width, height = struct.unpack(">II", ihdr[:8])
    num, den = max(1, round(delay_s * 1000)), 1000
    out = [b"\x89PNG\r\n\x1a\n", _chunk(b"IHDR", ihdr), _chunk(b"acTL", struct.pack(">II", len(frames), 0))]
    seq = 0
    for i, (h, data) in enumerate(frames):
        if h != ihdr:
            fail(f"{frame_files[i]}: another size or format than the first frame")
        out.append(_chunk(b"fcTL", struct.pack(">IIIIIHHBB", seq, width, height, 0, 0, num, den, 0, 0)))
        seq += 1
        if i == 0:
            out.append(_chunk(b"IDAT", data))
        else:
            out.append(_chunk(b"fdAT", struct.pack(">I", seq) + data))
            seq += 1
    out.append(_chunk(b"IEND", b""))
    return b"".join(out)


def frame_interval_s(run_dir):
    """render.every_s of the run (scenario.resolved.yaml), 0.1 s if it cannot be read."""
    path = os.path.join(run_dir, "scenario.resolved.yaml")
    if os.path.isfile(path):
        with open(path) as f:
            in_render = False
            for line in f:
                if re.match(r"^render:", line):
                    in_render = True
                    m = re.search(r"every_s:\s*([0-9.eE+-]+)", line)  # flow style on one line
                    if m:
                        return float(m.group(1))
                elif in_render:
                    m = re.match(r"^\s+every_s:\s*([0-9.eE+-]+)", line)
                    if m:
                        return float(m.group(1))
                    if re.match(r"^\S", line):
                        in_render = False
    return 0.1


def run_pictures(run_dir):
    """trajectory.png, and the video or the frames animation, of one run folder."""
    pics = {}
    traj = os.path.join(run_dir, "trajectory.png")
    if os.path.isfile(traj):
        pics["trajectory"] = data_uri(traj, "image/png")
    video = os.path.join(run_dir, "run.mp4")
    frames = sorted(glob.glob(os.path.join(run_dir, "frames", "frame_*.png")))
    if os.path.isfile(video) and os.path.getsize(video) <= MAX_VIDEO_BYTES:
        pics["video"] = data_uri(video, "video/mp4")
    elif frames:
        step = max(1, math.ceil(len(frames) / MAX_ANIMATION_FRAMES))
        chosen = frames[::step]
        apng = animated_png(chosen, frame_interval_s(run_dir) * step)
        pics["animation"] = "data:image/png;base64," + base64.b64encode(apng).decode("ascii")
        pics["animation_note"] = (f"{len(chosen)} of {len(frames)} frames" if step > 1 else f"{len(frames)} frames") + \
            f", real time ({frame_interval_s(run_dir) * step:g} s per picture)"
    return pics


# ---- the two kinds of folder -------------------------------------------------------------------

def ordered_metrics(keys):
    first = [k for k in FIRST if k in keys]
    return first + [k for k in keys if k not in first]


def comparison_context(folder):
    comp = read_json(os.path.join(folder, "comparison.json"))
    runs = comp.get("runs", [])
    paper = comp.get("paper_reference") or {}
    keys = []
    for r in runs:
        for k in r.get("metrics", {}):
            if k not in keys:
                keys.append(k)
    columns = []
    for r in runs:
        columns.append({"label": r["name"], "run": r["name"], "paper": False})
        if r["name"] in paper:
            columns.append({"label": f"{r['name']} (paper)", "run": r["name"], "paper": True})
    rows = []
    for k in ordered_metrics(keys):
        cells = []
        for c in columns:
            if c["paper"]:
                v = paper.get(c["run"], {}).get(k)
                cells.append({"text": "" if v is None else fmt(v), "paper": True})
            else:
                r = next(r for r in runs if r["name"] == c["run"])
                cells.append({"text": fmt(r.get("metrics", {}).get(k)) if k in r.get("metrics", {}) else "",
                              "paper": False})
        rows.append({"metric": k, "cells": cells})
    run_items = []
    for r in runs:
        d = os.path.join(folder, r.get("dir", r["name"]))
        status = "completed"
        mpath = os.path.join(d, "metrics.json")
        if os.path.isfile(mpath):
            status = read_json(mpath).get("status", status)
        run_items.append({"name": r["name"], "controller": r.get("controller", ""),
                          "inner_loop": r.get("inner_loop", ""), "status": status, **run_pictures(d)})
    title = comp.get("description") or comp.get("name") or os.path.basename(os.path.abspath(folder))
    return {"kind": "comparison", "title": title, "name": comp.get("name") or "", "columns": columns,
            "rows": rows, "runs": run_items, "has_paper": bool(paper),
            "plots": plots_of(folder, ["xy", "metrics", "sweep", "position_error", "heading_error", "wheels"])}


def read_csv(path):
    if not os.path.isfile(path):
        return []
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def experiment_context(folder):
    meta = read_json(os.path.join(folder, "experiment.json"))
    grid_keys = list(meta.get("grid", {}).keys())
    summary_path = os.path.join(folder, "summary.json")
    summary = read_json(summary_path) if os.path.isfile(summary_path) else []
    metrics = []
    for s in summary:
        if s["metric"] not in metrics:
            metrics.append(s["metric"])
    headline = [m for m in HEADLINE if m in metrics] or metrics[:3]

    def point(s):
        return ", ".join(f"{k}={s.get(k)}" for k in grid_keys) or str(s.get("grid_point", ""))

    summary_rows = [{"point": point(s), "entry": s["entry"], "metric": s["metric"], "n": s["n"],
                     "failed": s["failed"], "mean": fmt(s.get("mean")),
                     "ci": f"[{fmt(s.get('ci95_low'))}, {fmt(s.get('ci95_high'))}]", "p50": fmt(s.get("p50")),
                     "p95": fmt(s.get("p95")), "max": fmt(s.get("max"))}
                    for s in summary if s["metric"] in headline]
    paired_rows = []
    for p in read_csv(os.path.join(folder, "paired.csv")):
        if p["metric"] not in headline:
            continue
        num = lambda k: fmt(float(p[k])) if p[k] != "" else "n/a"  # noqa: E731
        paired_rows.append({"point": point(p), "a": p["a"], "b": p["b"], "metric": p["metric"], "n": p["n"],
                            "mean_diff": num("mean_diff"), "ci": f"[{num('ci95_low')}, {num('ci95_high')}]",
                            "p": num("wilcoxon_p"), "verdict": p.get("words") or p["verdict"],
                            "decided": p["verdict"].endswith(" better") or p["verdict"] == "equivalent"})
    sens_rows = [{"entry": s["entry"], "key": s["key"], "metric": s["metric"], "n": s["n"],
                  "rho": fmt(float(s["spearman_rho"])) if s["spearman_rho"] else "n/a",
                  "p": fmt(float(s["p"])) if s["p"] else "n/a"}
                 for s in read_csv(os.path.join(folder, "sensitivity.csv")) if s["metric"] in headline]
    kept = []
    for d in sorted(glob.glob(os.path.join(folder, "runs", "*", "*")))[:MAX_KEPT_RUNS]:
        if os.path.isdir(d):
            pics = run_pictures(d)
            pics.pop("animation", None)  # one picture per kept run: a page of animations is too heavy
            pics.pop("video", None)
            if pics:
                kept.append({"name": os.path.relpath(d, os.path.join(folder, "runs")), **pics})
    scenario = os.path.basename(meta.get("scenario", "")) or os.path.basename(os.path.abspath(folder))
    facts = [("scenario", meta.get("scenario", "")), ("entries", ", ".join(meta.get("entries", []))),
             ("trials per grid point", meta.get("trials", "")), ("grid points", meta.get("grid_points", "")),
             ("seed", meta.get("seed", "")), ("varied", ", ".join(meta.get("varied", [])))]
    return {"kind": "experiment", "title": f"Experiment: {scenario}", "facts": facts, "headline": headline,
            "summary": summary_rows, "paired": paired_rows, "sensitivity": sens_rows, "runs": kept,
            "has_stats": bool(summary),
            "plots": plots_of(folder, [f"box_{m}" for m in headline] + ["ecdf_max_error_norm_m"])}


def build(folder):
    try:
        import jinja2
    except ImportError:
        fail(f"jinja2 is not available for {sys.executable}: {INSTALL_HINT} (and run the script with /usr/bin/python3)")
    if os.path.isfile(os.path.join(folder, "comparison.json")):
        ctx = comparison_context(folder)
    elif os.path.isfile(os.path.join(folder, "experiment.json")):
        ctx = experiment_context(folder)
    elif os.path.isdir(folder):
        fail(f"{folder}: neither a comparison (comparison.json) nor an experiment (experiment.json) folder")
    else:
        fail(f"{folder}: no such folder")
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(HERE), autoescape=True, undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True)
    return env.get_template("report.html.j2").render(**ctx)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", help="a comparison or experiment folder")
    p.add_argument("--out", help="output file (default DIR/report.html)")
    args = p.parse_args(argv)
    page = build(args.dir)
    out = args.out or os.path.join(args.dir, "report.html")
    tmp = out + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(page)
    os.replace(tmp, out)  # a reader never sees half a page
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
