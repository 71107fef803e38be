#!/usr/bin/python3
"""Validation plot of `trackbench identify` (docs/identification.md).

    plot_identification.py DIR     DIR holds identification.json, identification.csv
                                   and step_response.csv

Writes DIR/identification.png and .svg: per channel, the measured output against the output
simulated from the input alone (the estimation part shaded, the validation part's fit in the
title), a zoom on the first two seconds of validation data (with the --reference-model's output
when there is one), and the step responses of every identified model.

Needs matplotlib and numpy for /usr/bin/python3: apt-get install python3-matplotlib python3-numpy
"""
import csv
import json
import os
import sys


def main(argv):
    if len(argv) != 2 or argv[1] in ("-h", "--help"):
        print(__doc__)
        return 0 if len(argv) == 2 else 2
    d = argv[1]
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as e:
        sys.exit(f"plot_identification.py: {e.name} is not available for {sys.executable}: "
                 "apt-get install python3-matplotlib python3-numpy")
    matplotlib.rcParams["svg.hashsalt"] = "trackbench"
    matplotlib.rcParams.update({"figure.dpi": 110, "savefig.dpi": 130, "axes.grid": True, "grid.alpha": 0.35,
                                "legend.fontsize": "small"})
    with open(os.path.join(d, "identification.json")) as f:
        info = json.load(f)
    with open(os.path.join(d, "identification.csv")) as f:
        rows = list(csv.DictReader(f))
    with open(os.path.join(d, "step_response.csv")) as f:
        steps = list(csv.DictReader(f))
    t = [float(r["t"]) for r in rows]
    channels = [c[len("y_"):] for c in rows[0].keys() if c.startswith("y_")]
    own = {m["name"]: m for m in info["models"]}
    first = info["models"][0]
    split = first["fit"][first["channels"][0]]["estimation_samples"]
    fig, axes = plt.subplots(len(channels) + 1, 2, figsize=(12, 3.2 * (len(channels) + 1)), squeeze=False)
    for i, ch in enumerate(channels):
        y = [float(r["y_" + ch]) for r in rows]
        yh = [float(r["yhat_" + ch]) for r in rows]
        ax = axes[i][0]
        ax.axvspan(t[0], t[split - 1], color="0.9", label="estimation")
        ax.plot(t, y, lw=0.6, label="measured")
        ax.plot(t, yh, lw=0.6, label="simulated (model " + ch + ")")
        fit = own[ch]["fit"][ch]["validation_pct"] if ch in own else float("nan")
        ax.set_title(f"{ch}: validation fit {fit:.2f} %")
        ax.set_xlabel("t [s]")
        ax.set_ylabel("wheel speed [rad/s]")
        ax.legend(loc="upper right")
        ax = axes[i][1]
        end = min(len(t), split + int(round(2.0 / max(t[1] - t[0], 1e-9))))
        ax.plot(t[split:end], y[split:end], ".", ms=2.5, label="measured")
        ax.plot(t[split:end], yh[split:end], lw=1.0, label="simulated")
        if "yref_" + ch in rows[0]:
            ref = info.get("reference_model", {})
            rfit = ref.get("fit", {}).get(ch, {}).get("validation_pct", float("nan"))
            ax.plot(t[split:end], [float(r["yref_" + ch]) for r in rows[split:end]], "--", lw=0.8,
                    label=f"reference model ({rfit:.2f} %)")
        ax.plot(t[split:end], [float(r["u_" + ch]) for r in rows[split:end]], lw=0.6, alpha=0.5, label="input u")
        ax.set_title(f"{ch}: first 2 s of validation data")
        ax.set_xlabel("t [s]")
        ax.legend(loc="upper right")
    ax = axes[-1][0]
    ts = [float(r["t"]) for r in steps]
    for name in steps[0].keys():
        if name == "t":
            continue
        m = own.get(name, {})
        # The fitted dynamics as identify prints them: time constants for real poles, wn and zeta
        # for a complex pair only (wn and zeta are null in the JSON when every pole is real).
        label = f"{name}: {m.get('dynamics', '')}"
        ax.step(ts, [float(r[name]) for r in steps], where="post", label=label)
    ax.set_title("unit step response of the identified models")
    ax.set_xlabel("t [s]")
    ax.legend(loc="lower right")
    axes[-1][1].axis("off")
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(d, "identification." + ext), metadata={"Date": None} if ext == "svg" else None)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
