#!/usr/bin/python3
"""Plots for `qvsim paper --out DIR`: reads DIR/manifest.csv and the CSVs it lists, writes PNGs.

Run with Debian's /usr/bin/python3 (python3-matplotlib); `qvsim paper` does that itself.
Exit status 3 means matplotlib (or numpy) is not importable; the last line printed says why,
and `qvsim paper` copies it into summary.md.
"""
import csv
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")  # no display needed
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as error:
    print(f"matplotlib/numpy is not importable by {sys.executable}: {error}")
    sys.exit(3)

COLUMNS = "t,qx,qy,qz,qw,wx,wy,wz,energy,hx,hy,hz,newton_iters".split(",")
COL = {name: i for i, name in enumerate(COLUMNS)}
STYLE = {
    "vi": dict(color="tab:blue", lw=1.4),
    "rk4": dict(color="tab:orange", lw=1.0),
    "midpoint": dict(color="tab:green", lw=1.0),
    "rk45": dict(color="tab:red", lw=1.0),
    "ref": dict(color="black", lw=0.8, ls="--"),
}
TINY = 1e-17  # floor for log plots of errors that are exactly zero


def load(directory, name):
    path = os.path.join(directory, name)
    with open(path) as f:
        header = f.readline().strip()
    if header != ",".join(COLUMNS):
        raise SystemExit(f"{path}: unexpected header {header!r}")
    return np.atleast_2d(np.loadtxt(path, delimiter=",", skiprows=1))


def label(row):
    return row["method"] if row["status"] == "completed" else f"{row['method']} ({row['status']})"


def save(fig, directory, name):
    fig.tight_layout()
    fig.savefig(os.path.join(directory, name), dpi=110)
    plt.close(fig)
    print(f"wrote {name}")


def free_body(directory, runs):
    data = {r["method"]: load(directory, r["file"]) for r in runs}
    detail = {r["method"]: load(directory, r["detail_file"]) for r in runs if r["detail_file"]}

    fig, ax = plt.subplots(figsize=(9, 5))
    for r in runs:
        d = data[r["method"]]
        e0 = d[0, COL["energy"]]
        err = np.abs(d[:, COL["energy"]] - e0) / e0
        ax.semilogy(d[1:, 0], np.maximum(err[1:], TINY), label=label(r), **STYLE[r["method"]])
    ax.set(xlabel="t (s)", ylabel="|E - E0| / E0", title="(A) free body, h = 0.2 s: relative energy error")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save(fig, directory, "A_energy_error.png")

    fig, ax = plt.subplots(figsize=(9, 5))
    for r in runs:
        d = data[r["method"]]
        h = d[:, [COL["hx"], COL["hy"], COL["hz"]]]
        drift = np.linalg.norm(h - h[0], axis=1) / np.linalg.norm(h[0])
        ax.semilogy(d[1:, 0], np.maximum(drift[1:], TINY), label=label(r), **STYLE[r["method"]])
    ax.set(xlabel="t (s)", ylabel="|h - h0| / |h0|", title="(A) inertial angular momentum drift")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save(fig, directory, "A_momentum_drift.png")

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for k, name in enumerate(["hx", "hy", "hz"]):
        for r in runs:
            d = data[r["method"]]
            axes[k].plot(d[:, 0], d[:, COL[name]], label=label(r), **STYLE[r["method"]])
        # Frame the fixed-step methods; a diverging run (rk45) leaves the frame instead of
        # flattening the others into one line.
        bounded = [data[r["method"]][:, COL[name]] for r in runs if r["method"] != "rk45"]
        if bounded:
            lo = min(b.min() for b in bounded)
            hi = max(b.max() for b in bounded)
            pad = max(0.5 * (hi - lo), 0.01 * abs(data[runs[0]["method"]][0, COL[name]]), 1e-3)
            axes[k].set_ylim(lo - pad, hi + pad)
        axes[k].set_ylabel(f"{name} (N m s)")
        axes[k].grid(True, alpha=0.3)
    axes[0].set_title("(A) inertial angular momentum components (a diverging rk45 leaves the frame)")
    axes[0].legend(fontsize="small")
    axes[-1].set_xlabel("t (s)")
    save(fig, directory, "A_momentum.png")

    fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
    for k, name in enumerate(["wx", "wy", "wz"]):
        for r in runs:
            if r["method"] in detail:
                d = detail[r["method"]]
                axes[k].plot(d[:, 0], d[:, COL[name]], label=label(r), **STYLE[r["method"]])
        axes[k].set_ylabel(f"{name} (rad/s)")
        axes[k].grid(True, alpha=0.3)
    axes[0].set_title("(A) body rates, first 100 s (every step)")
    axes[0].legend(fontsize="small")
    axes[-1].set_xlabel("t (s)")
    save(fig, directory, "A_omega.png")


def damper(directory, runs):
    cases = sorted({r["damping"] for r in runs}, key=float)
    data = {(r["damping"], r["method"]): load(directory, r["file"]) for r in runs}
    by_case = {c: [r for r in runs if r["damping"] == c] for c in cases}

    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    for ax, c in zip(axes.flat, cases):
        e0 = data[(c, "ref")][0, COL["energy"]]
        for r in by_case[c]:
            d = data[(c, r["method"])]
            ax.plot(d[:, 0], d[:, COL["energy"]], label=label(r), **STYLE[r["method"]])
        ax.set_ylim(0.8, 1.05 * e0)  # a blown-up run leaves the frame instead of hiding the others
        ax.set(title=f"(B) C = {c} N m s", xlabel="t (s)", ylabel="E (J)")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small")
    save(fig, directory, "B_energy.png")

    fig, axes = plt.subplots(2, 2, figsize=(11, 8), sharex=True)
    for ax, c in zip(axes.flat, cases):
        ref = data[(c, "ref")][:, COL["energy"]]
        for r in by_case[c]:
            if r["method"] == "ref":
                continue
            d = data[(c, r["method"])]
            n = min(len(d), len(ref))
            err = np.abs(d[:n, COL["energy"]] - ref[:n])
            ax.semilogy(d[1:n, 0], np.maximum(err[1:], TINY), label=label(r), **STYLE[r["method"]])
        ax.set(title=f"(B) C = {c}: |E - E_ref|", xlabel="t (s)", ylabel="J")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
    save(fig, directory, "B_energy_error.png")

    for quantity, names, unit in (("momentum", ["hx", "hy", "hz"], "N m s"), ("omega", ["wx", "wy", "wz"], "rad/s")):
        fig, axes = plt.subplots(len(cases), 3, figsize=(13, 2.6 * len(cases)), sharex=True, squeeze=False)
        for i, c in enumerate(cases):
            ref = data[(c, "ref")]
            for k, name in enumerate(names):
                ax = axes[i, k]
                for r in by_case[c]:
                    d = data[(c, r["method"])]
                    ax.plot(d[:, 0], d[:, COL[name]], label=label(r), **STYLE[r["method"]])
                lo, hi = ref[:, COL[name]].min(), ref[:, COL[name]].max()
                pad = 0.2 * max(hi - lo, 0.05)
                ax.set_ylim(lo - pad, hi + pad)  # keep the frame on the physical solution
                ax.set_title(f"C = {c}: {name} ({unit})", fontsize="small")
                ax.grid(True, alpha=0.3)
        axes[0, 0].legend(fontsize="x-small")
        for ax in axes[-1]:
            ax.set_xlabel("t (s)")
        save(fig, directory, f"B_{quantity}.png")


def main():
    if len(sys.argv) != 2:
        raise SystemExit("usage: paper_plots.py DIR")
    directory = sys.argv[1]
    with open(os.path.join(directory, "manifest.csv")) as f:
        runs = list(csv.DictReader(f))
    free_body(directory, [r for r in runs if r["section"] == "A"])
    damper(directory, [r for r in runs if r["section"] == "B"])


if __name__ == "__main__":
    main()
