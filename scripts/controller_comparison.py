#!/usr/bin/python3
"""The comparison of every tracking controller (issue 22, item 5): runs the experiments of
scenarios/experiments/controllers/ (200 paired trials each on the kinematic plant, the robot drawn
away from the model), a Bullet confirmation of one of them, and the nominal run of each controller
on each reference one at a time for its step times, and writes docs/controller-comparison.md: per
reference, who wins which metric, by how much (the paired verdict against the runner-up), and at
what compute cost.

  scripts/controller_comparison.py                       # run what is missing, then write the page
  scripts/controller_comparison.py --trials 20           # a quicker look (the page says so)
  scripts/controller_comparison.py --trials circle=50    # fewer trials for one experiment only
  scripts/controller_comparison.py --no-run              # only rewrite the page from runs/

An experiment folder that exists is resumed by trackbench (cells already there are kept), so an
interrupted comparison goes on where it stopped. Every figure on the page comes from the files in
the folders it names; docs/outputs.md defines the metrics, docs/experiments.md the verdicts.
"""
import argparse
import csv
import json
import os
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
EXPERIMENTS = ["figure_eight", "route_l", "circle"]
TITLES = {
    "figure_eight": "Figure eight (2 m by 1 m, one lap in 60 s)",
    "route_l": "L route (straight, arc, straight, stop; 40 s)",
    "circle": "Table I's circle (radius 1 m, 200 s, from the paper's start pose)",
}
# The metrics of the page: name, heading, scale to the unit shown, unit.
METRICS = [
    ("rms_error_m", "rms position error", 1000.0, "mm"),
    ("max_error_norm_m", "max position error", 1000.0, "mm"),
    ("rms_cross_track_m", "rms cross-track", 1000.0, "mm"),
    ("max_heading_error_rad", "max heading error", 1.0, "rad"),
    ("control_effort", "control effort", 1.0, "(rad/s)^2 s"),
]
BULLET_EXPERIMENT = "figure_eight"


def say(text):
    print("controller_comparison: " + text, file=sys.stderr, flush=True)


def run(cmd):
    say(" ".join(str(c) for c in cmd))
    done = subprocess.run([str(c) for c in cmd])
    if done.returncode != 0:
        sys.exit("controller_comparison: failed (exit %d): %s" % (done.returncode, " ".join(str(c) for c in cmd)))


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    try:
        return float(text)
    except (TypeError, ValueError):
        return float("nan")


def fmt(value, digits=3):
    if value != value:  # NaN
        return "n/a"
    if value == 0:
        return "0"
    return "%.*g" % (digits, value)


def entries_of(summary):
    seen = []
    for row in summary:
        if row["entry"] not in seen:
            seen.append(row["entry"])
    return seen


def summary_table(folder):
    """{(entry, metric): row} of summary.csv (grid point 0: these experiments have no grid)."""
    return {(r["entry"], r["metric"]): r for r in read_csv(folder / "summary.csv") if r["grid_point"] == "0"}


def paired_row(folder, a, b, metric):
    """The paired row of a and b for the metric, oriented a - b (a row b - a is turned round)."""
    for r in read_csv(folder / "paired.csv"):
        if r["grid_point"] != "0" or r["metric"] != metric:
            continue
        if r["a"] == a and r["b"] == b:
            return r, False
        if r["a"] == b and r["b"] == a:
            return r, True
    return None, False


def verdict_text(row, flipped, a, b, scale, unit):
    """'by 4.1 mm [95 % CI 3.9, 4.3], paired verdict: A better' (a is the winner by the mean)."""
    if row is None:
        return "no paired row"
    sign = -1.0 if flipped else 1.0
    mean = sign * number(row["mean_diff"]) * scale
    lo, hi = sorted([sign * number(row["ci95_low"]) * scale, sign * number(row["ci95_high"]) * scale])
    verdict = row["verdict"]
    if flipped:
        verdict = {"A better": "B better", "B better": "A better"}.get(verdict, verdict)
    named = verdict.replace("A better", a + " better").replace("B better", b + " better")
    return "%s - %s = %s %s [95 %% CI %s, %s]; verdict: %s (n = %s)" % (
        a, b, fmt(mean), unit, fmt(lo), fmt(hi), named, row["n"])


def file_trials(name):
    """experiment.trials of the shipped experiment file (0 when it cannot be read)."""
    try:
        import yaml
        with open(ROOT / "scenarios" / "experiments" / "controllers" / (name + ".yaml")) as f:
            return int(yaml.safe_load(f)["experiment"]["trials"])
    except Exception:  # the page is still written, without the comparison with the file
        return 0


def step_times(folder):
    """{entry: metrics.json} of a compare folder (each controller's nominal run, one at a time)."""
    out = {}
    for sub in sorted(folder.iterdir()):
        m = sub / "metrics.json"
        if sub.is_dir() and m.exists():
            out[sub.name] = json.loads(m.read_text())
    return out


def write_page(args, runs):
    lines = []
    w = lines.append
    trials_note = ""
    w("# How the tracking controllers compare")
    w("")
    w("Generated by `scripts/controller_comparison.py` (do not edit by hand): the experiments of")
    w("`scenarios/experiments/controllers/`, every tracking controller at its defaults on the same")
    w("robot, drawn per trial away from the model the controllers were given: each wheel's radius")
    w("(+-1.5 %), the track (+-3 %), each motor's DC gain (+-10 %) and bandwidth (+-30 %), 0 to 2")
    w("periods of command latency and the encoder resolution (512 to 4096 counts). The draws of a")
    w("trial are the same for every controller (paired: docs/experiments.md). Kinematic plant;")
    w("the Bullet confirmation below repeats one of them in physics. Metrics: docs/outputs.md;")
    w("verdicts and their intervals: docs/experiments.md, \"Verdicts\".")
    w("")
    w("Compute cost: each controller's nominal run on the same reference, run alone (`trackbench")
    w("compare -j 1`), with every step timed in the loop (`step_time_*`, wall clock, this")
    w("machine: %s, %d cores). A step longer than the 10 ms period misses its deadline." %
      (platform.processor() or platform.machine(), os.cpu_count() or 0))
    w("")
    headline = []
    for name in EXPERIMENTS:
        folder = runs / ("controllers_" + name)
        if not (folder / "summary.csv").exists():
            w("## " + TITLES[name])
            w("")
            w("Not run (no %s)." % (folder / "summary.csv"))
            w("")
            continue
        summary = summary_table(folder)
        entries = entries_of(read_csv(folder / "summary.csv"))
        n_trials = max(int(number(summary.get((e, "rms_error_m"), {}).get("n", "0")) or 0) for e in entries)
        times = step_times(runs / ("controllers_" + name + "_nominal"))
        w("## " + TITLES[name])
        w("")
        w("%d trial%s per controller (`%s`). Mean over the trials [95 %% interval of the mean]; the" %
          (n_trials, "" if n_trials == 1 else "s", folder.name))
        w("best mean of each column in bold. `failed` counts runs that did not complete.")
        asked = file_trials(name)
        if asked and n_trials < asked:
            w("")
            w("**Fewer trials than the experiment asks for:** %d of the %d of `scenarios/experiments/controllers/%s.yaml`"
              " (a shorter run, `--trials %s=%d`); the intervals are wider accordingly." % (n_trials, asked, name, name, n_trials))
        w("")
        head = ["controller"] + ["%s [%s]" % (h, u) for _, h, _, u in METRICS] + \
            ["step p50 / p99 / max [us]", "deadline misses", "failed"]
        w("| " + " | ".join(head) + " |")
        w("|" + "---|" * len(head))
        best = {}
        for metric, _, _, _ in METRICS:
            means = [(number(summary[(e, metric)]["mean"]), e) for e in entries if (e, metric) in summary]
            means = [m for m in means if m[0] == m[0]]
            best[metric] = sorted(means) if means else []
        for e in entries:
            cells = [e]
            failed = 0
            for metric, _, scale, _ in METRICS:
                row = summary.get((e, metric))
                if row is None:
                    cells.append("n/a")
                    continue
                failed = max(failed, int(number(row["failed"]) or 0))
                text = "%s [%s, %s]" % (fmt(number(row["mean"]) * scale), fmt(number(row["ci95_low"]) * scale),
                                        fmt(number(row["ci95_high"]) * scale))
                if best[metric] and best[metric][0][1] == e:
                    text = "**" + text + "**"
                cells.append(text)
            t = times.get(e, {})
            us = [number(t.get(k)) * 1e6 for k in ("step_time_p50_s", "step_time_p99_s", "step_time_max_s")]
            cells.append(" / ".join(fmt(x) for x in us))
            cells.append(fmt(number(t.get("step_deadline_misses")), 6))
            cells.append(str(failed))
            w("| " + " | ".join(cells) + " |")
        w("")
        # A controller may track the position while facing backwards (driving in reverse): the
        # position metrics alone would call it the best. Say so wherever the heading error in the
        # window passes a quarter turn.
        reversed_ = set()
        for e in entries:
            row = summary.get((e, "max_heading_error_rad"))
            if row is not None and number(row["max"]) > 1.5708:
                reversed_.add(e)
                w("Note: %s's heading error in the tracking window reaches %s rad (mean of the maxima %s rad):"
                  " beyond a quarter turn it is not facing the way the reference goes (at pi it drives"
                  " backwards), whatever its position errors say." % (e, fmt(number(row["max"])), fmt(number(row["mean"]))))
                w("")
        w("Who wins each metric, and by how much against the runner-up (paired over the trials both")
        w("completed; mean of winner - runner-up, lower is better):")
        w("")
        for metric, heading, scale, unit in METRICS:
            ranked = best[metric]
            if len(ranked) < 2:
                continue
            (m1, a), (m2, b) = ranked[0], ranked[1]
            row, flipped = paired_row(folder, a, b, metric)
            w("- **%s**: %s (%s %s), then %s (%s %s): %s." % (
                heading, a, fmt(m1 * scale), unit, b, fmt(m2 * scale), unit,
                verdict_text(row, flipped, a, b, scale, unit)))
            if metric == "rms_error_m":
                winner = a + (" (faces backwards: see the note)" if a in reversed_ else "")
                headline.append((TITLES[name], winner, b, verdict_text(row, flipped, a, b, scale, unit)))
        w("")
    bullet = runs / ("controllers_" + BULLET_EXPERIMENT + "_bullet")
    w("## Bullet confirmation: " + TITLES[BULLET_EXPERIMENT])
    w("")
    if (bullet / "summary.csv").exists():
        phy = summary_table(bullet)
        entries = entries_of(read_csv(bullet / "summary.csv"))
        n = max(int(number(phy.get((e, "rms_error_m"), {}).get("n", "0")) or 0) for e in entries)
        # The kinematic screening over the same trials (trial t draws the same robot in both).
        kin = {}
        sums = {}
        for r in read_csv(runs / ("controllers_" + BULLET_EXPERIMENT) / "trials.csv"):
            if int(r["trial"]) < n and r["status"] == "completed":
                sums.setdefault(r["entry"], []).append(number(r["rms_error_m"]))
        for e, v in sums.items():
            kin[(e, "rms_error_m")] = {"mean": str(sum(v) / len(v))}
        w("The same experiment with `plant.model: bullet`, %d trial%s (the first %d of the kinematic" % (n, "" if n == 1 else "s", n))
        w("screening's draws: trial t draws the same values whatever the number of trials). Rank by")
        w("rms position error on each plant; a controller whose rank moves is one the kinematic")
        w("screening misjudges.")
        w("")
        w("| controller | rms error, kinematic [mm] | rank | rms error, Bullet [mm] | rank | failed (Bullet) |")
        w("|---|---|---|---|---|---|")
        rk = sorted((number(kin[(e, "rms_error_m")]["mean"]), e) for e in entries if (e, "rms_error_m") in kin)
        rp = sorted((number(phy[(e, "rms_error_m")]["mean"]), e) for e in entries if (e, "rms_error_m") in phy)
        rank_k = {e: i + 1 for i, (_, e) in enumerate(rk)}
        rank_p = {e: i + 1 for i, (_, e) in enumerate(rp)}
        for e in entries:
            k = number(kin.get((e, "rms_error_m"), {}).get("mean"))
            p = number(phy.get((e, "rms_error_m"), {}).get("mean"))
            w("| %s | %s | %s | %s | %s | %s |" % (e, fmt(k * 1000), rank_k.get(e, "-"), fmt(p * 1000),
                                                   rank_p.get(e, "-"), phy.get((e, "rms_error_m"), {}).get("failed", "-")))
        w("")
        w("(Both columns over the same %d trials: the same drawn robots on each plant.)" % n)
    else:
        w("Not run (no %s)." % (bullet / "summary.csv"))
    w("")
    w("## Headline")
    w("")
    w("| reference | lowest rms position error | runner-up | by how much (paired) |")
    w("|---|---|---|---|")
    for title, a, b, text in headline:
        w("| %s | %s | %s | %s |" % (title, a, b, text))
    w("")
    Path(args.page).write_text("\n".join(lines) + "\n")
    say("wrote " + str(args.page))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog="\n\n".join(__doc__.split("\n\n")[1:]))
    p.add_argument("--trackbench", default=str(ROOT / "build" / "apps" / "trackbench"), help="the trackbench executable")
    p.add_argument("--runs", default=str(ROOT / "runs" / "controller_comparison"), help="where the experiment folders go")
    p.add_argument("--page", default=str(ROOT / "docs" / "controller-comparison.md"), help="the page to write")
    p.add_argument("--trials", action="append", default=[],
                   help="trials per experiment (default: the files' 200): N for all, or NAME=N for one (repeatable)")
    p.add_argument("--bullet-trials", type=int, default=10, help="trials of the Bullet confirmation (default 10)")
    p.add_argument("-j", "--jobs", type=int, default=os.cpu_count() or 1, help="cells in parallel")
    p.add_argument("--no-run", action="store_true", help="only write the page from the folders there are")
    args = p.parse_args()
    runs = Path(args.runs)
    runs.mkdir(parents=True, exist_ok=True)
    if not args.no_run:
        tb = args.trackbench
        folder = ROOT / "scenarios" / "experiments" / "controllers"
        trials = {}
        for t in args.trials:
            name, _, n = t.rpartition("=")
            for e in ([name] if name else EXPERIMENTS):
                if e not in EXPERIMENTS or not n.isdigit() or int(n) < 1:
                    sys.exit("controller_comparison: --trials %s: expected N or NAME=N with NAME one of %s" %
                             (t, ", ".join(EXPERIMENTS)))
                trials[e] = int(n)
        for name in EXPERIMENTS:
            extra = ["--set", "experiment.trials=%d" % trials[name]] if name in trials else []
            run([tb, "experiment", folder / (name + ".yaml"), "--out", runs / ("controllers_" + name), "-j", args.jobs,
                 "--no-report"] + extra)
            # The step times: each controller alone on the nominal robot, one run at a time.
            run([tb, "compare", folder / (name + ".yaml"), "--out", runs / ("controllers_" + name + "_nominal"), "-j", "1",
                 "-q", "--no-plots", "--no-report"])
        run([tb, "experiment", folder / (BULLET_EXPERIMENT + ".yaml"), "--out",
             runs / ("controllers_" + BULLET_EXPERIMENT + "_bullet"), "-j", args.jobs, "--no-report",
             "--set", "plant.model=bullet", "--set", "experiment.trials=%d" % args.bullet_trials])
    write_page(args, runs)


if __name__ == "__main__":
    main()
