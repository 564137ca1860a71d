#!/usr/bin/python3
"""lambda(t) of several runs in one plot, against the law.
usage: plot_lambda_t.py OUT.png LABEL=FILE.csv [LABEL=FILE.csv ...]
Each FILE.csv is the output of `granstat sim.h5 wavelength --every W -o FILE.csv`
(one row per window of cycles: cycle_from, cycle_to, ..., lambda_over_H,
law_over_H). Plots lambda/H at each window's middle cycle, one line per run,
and the law 1 + 1.1 f*^-1.32 (Umbanhowar & Swinney 2000) of each run dashed."""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

NEED = ("cycle_from", "cycle_to", "lambda_over_H", "law_over_H")


def read(path):
    try:
        with open(path, newline="") as fh:
            rows = list(csv.DictReader(fh))
    except OSError as e:
        sys.exit(f"plot_lambda_t.py: {path}: {e.strerror}")
    if not rows or any(k not in rows[0] for k in NEED):
        sys.exit(f"plot_lambda_t.py: {path}: no windows, or not a granstat wavelength --every CSV "
                 f"(needs columns {', '.join(NEED)})")
    try:
        pts = [(0.5 * (float(r["cycle_from"]) + float(r["cycle_to"])), float(r["lambda_over_H"]))
               for r in rows]
        return float(rows[0]["law_over_H"]), pts
    except ValueError:
        sys.exit(f"plot_lambda_t.py: {path}: a value in {', '.join(NEED)} is not a number")


def main():
    if len(sys.argv) < 3 or not sys.argv[1].endswith(".png"):
        sys.exit("usage: plot_lambda_t.py OUT.png LABEL=FILE.csv [LABEL=FILE.csv ...]")
    fig, ax = plt.subplots(figsize=(8, 4.5), dpi=125)
    laws = set()
    for arg in sys.argv[2:]:
        label, _, path = arg.rpartition("=")
        if not path or not label:
            sys.exit(f"plot_lambda_t.py: {arg}: expected LABEL=FILE.csv")
        law, pts = read(path)
        laws.add(round(law, 4))
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", ms=3, label=label)
    for law in sorted(laws):
        ax.axhline(law, ls="--", lw=1, color="k")
        ax.text(ax.get_xlim()[1], law, f" law {law:.2f}", va="center", fontsize=8)
    ax.set_xlabel("drive cycle (middle of a window)")
    ax.set_ylabel("lambda / H (peak of the top surface's spectrum)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[1])


main()
