#!/usr/bin/env python3
"""Plots of a sweep's summary.csv (written by `roverloop sweep`): the success rate with its 95 %
Wilson interval against the first swept parameter, one line per value of the second (and per
scenario), and the outcome breakdown of every configuration. Usage: sweep_plot.py CSV OUTDIR"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(text):
    try:
        return float(text)
    except ValueError:
        return text


def main(path, out):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        return
    cols = list(rows[0].keys())
    axes = cols[cols.index("scenario") + 1:cols.index("episodes")]
    x_axis = axes[0]
    group_axes = axes[1:]

    fig, ax = plt.subplots(figsize=(7, 4.5))
    groups = {}
    for r in rows:
        key = (r["scenario"],) + tuple(r[a] for a in group_axes)
        groups.setdefault(key, []).append(r)
    for key, rs in sorted(groups.items()):
        rs.sort(key=lambda r: number(r[x_axis]))
        xs = [number(r[x_axis]) for r in rs]
        p = [float(r["success_rate"]) for r in rs]
        lo = [p[i] - float(r["success_low95"]) for i, r in enumerate(rs)]
        hi = [float(r["success_high95"]) - p[i] for i, r in enumerate(rs)]
        label = ", ".join([key[0]] + [f"{a.split('.')[-1]}={v}" for a, v in zip(group_axes, key[1:])])
        ax.errorbar(xs, p, yerr=[lo, hi], marker="o", capsize=4, label=label)
    ax.set_xlabel(x_axis)
    ax.set_ylabel("success rate (95 % Wilson interval)")
    ax.set_ylim(-0.02, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{out}/success_rate.png", dpi=110)

    fig, ax = plt.subplots(figsize=(max(6, 0.5 * len(rows) + 2), 4.5))
    kinds = [("success_rate", "success", "#3a3"), ("collision_rate", "collision", "#d33"),
             ("timeout_rate", "timeout", "#e90"), ("stuck_rate", "stuck", "#888"),
             ("other_rate", "other", "#639")]
    bottom = [0.0] * len(rows)
    labels = [r["config"] for r in rows]
    for col, name, colour in kinds:
        v = [float(r[col]) for r in rows]
        ax.bar(labels, v, bottom=bottom, label=name, color=colour)
        bottom = [b + x for b, x in zip(bottom, v)]
    ax.set_xlabel("configuration (see summary.csv)")
    ax.set_ylabel("fraction of episodes")
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(f"{out}/outcomes.png", dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
