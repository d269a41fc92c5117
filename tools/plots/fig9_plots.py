#!/usr/bin/python3
"""Plot for `qvsim fig9 --out DIR`: reads DIR/fig9.csv, writes DIR/fig9.png.

Two panels against the sample period (log axes): (a) the posterior RMS attitude error, (b) the
mean 6-dof NEES with its nominal value 6. Cells where every run diverged have no value; they are
drawn as crosses on the top edge of panel (a). Run with Debian's /usr/bin/python3
(python3-matplotlib); `qvsim fig9` does that itself. Exit status 3 means matplotlib is not
importable; the last line printed says why.
"""
import csv
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")  # no display needed
    import matplotlib.pyplot as plt
except ImportError as error:
    print(f"matplotlib is not importable by {sys.executable}: {error}")
    sys.exit(3)

HEADER = ["filter", "period_s", "rms_deg", "nees", "diverged", "runs"]
STYLE = {
    "ekf-eu": dict(color="tab:red", marker="v"),
    "ekf-e1": dict(color="tab:orange", marker="s"),
    "ekf-es": dict(color="tab:olive", marker="D"),
    "ekf-d1": dict(color="tab:purple", marker="^"),
    "ekf-ds": dict(color="black", marker="o", markersize=8, markerfacecolor="none"),
    "vi-1": dict(color="tab:blue", marker="P"),
    "vi-s": dict(color="tab:cyan", marker="x"),
}


def read(path):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        if header != HEADER:
            raise SystemExit(f"{path}: unexpected header {header!r}")
        rows = {}
        for filt, period, rms, nees, diverged, runs in reader:
            rows.setdefault(filt, []).append(
                (float(period), float(rms), float(nees), int(diverged), int(runs)))
    return rows


def main(directory):
    rows = read(os.path.join(directory, "fig9.csv"))
    fig, (ax_rms, ax_nees) = plt.subplots(1, 2, figsize=(12, 5))
    finite_rms = [r[1] for cells in rows.values() for r in cells if math.isfinite(r[1])]
    top = max(finite_rms) * 2.0 if finite_rms else 10.0
    for filt, cells in rows.items():
        style = dict(STYLE.get(filt, {}), lw=1.3)
        ok = [c for c in cells if math.isfinite(c[1])]
        ax_rms.plot([c[0] for c in ok], [c[1] for c in ok], label=filt, **style)
        lost = [c[0] for c in cells if not math.isfinite(c[1])]
        if lost:
            ax_rms.plot(lost, [top] * len(lost), ls="none", marker="x", color=style.get("color"), ms=9)
        ax_nees.plot([c[0] for c in ok], [c[2] for c in ok], label=filt, **style)
        for period, rms, _, diverged, runs in ok:
            if diverged:
                ax_rms.annotate(f"{diverged}/{runs}", (period, rms), textcoords="offset points",
                                xytext=(4, 4), fontsize=7, color=style.get("color"))
    runs = max(c[4] for cells in rows.values() for c in cells)
    ax_rms.set(xscale="log", yscale="log", xlabel="sample period Δt [s]", ylabel="posterior RMS attitude error [deg]",
               title=f"(a) RMS over t ≥ 200 s, {runs} runs (× on top: all runs diverged)")
    ax_nees.axhline(6.0, color="gray", ls="--", lw=0.8, label="nominal 6")
    ax_nees.set(xscale="log", yscale="log", xlabel="sample period Δt [s]", ylabel="mean NEES (6-dof)",
                title="(b) consistency")
    for ax in (ax_rms, ax_nees):
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(directory, "fig9.png"), dpi=110)
    print("wrote fig9.png")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit("usage: fig9_plots.py DIR")
    main(sys.argv[1])
