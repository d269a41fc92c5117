#!/usr/bin/python3
"""Plots and index.html for `qvsim report REC --out DIR`.

Reads what the C++ command wrote into DIR (report.json and the CSVs of
tools/qvsim/report_tables.hpp) and draws; it computes nothing but histogram bins, so every number
has one source. Writes the PNGs below and, last, DIR/index.html showing them with the key figures.
A plot whose data the recording does not have is not drawn; index.html says why.

Run with Debian's /usr/bin/python3 (python3-matplotlib, python3-numpy); `qvsim report` does that
itself. Exit status 3 means matplotlib/numpy is not importable; the last line printed says why.
The PNG names must stay in step with kOutputs in tools/qvsim/report_command.cpp, which removes an
earlier report's files.
"""
import csv
import html
import json
import math
import os
import sys
import warnings

try:
    import matplotlib

    matplotlib.use("Agg")  # no display needed
    import matplotlib.pyplot as plt
    import numpy as np
except ImportError as error:
    print(f"matplotlib/numpy is not importable by {sys.executable}: {error}")
    sys.exit(3)

AXES = "xyz"
AXIS_COLORS = ["tab:red", "tab:green", "tab:blue"]


def table(directory, name):
    """A numeric CSV as {column: array}; empty arrays when it has no rows."""
    path = os.path.join(directory, name)
    with open(path) as f:
        header = f.readline().strip().split(",")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "input contained no data"
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.size == 0:
        data = np.zeros((0, len(header)))
    return {column: data[:, i] for i, column in enumerate(header)}


def rows(directory, name):
    with open(os.path.join(directory, name), newline="") as f:
        return list(csv.DictReader(f))


def fmt(x, spec=".4g"):
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


class Gallery:
    """The plots drawn so far, and the ones left out with the reason."""

    def __init__(self, directory):
        self.directory = directory
        self.drawn = []  # (file, title, caption)
        self.skipped = []  # (title, reason)

    def save(self, fig, name, title, caption):
        fig.tight_layout()
        fig.savefig(os.path.join(self.directory, name), dpi=100)
        plt.close(fig)
        self.drawn.append((name, title, caption))
        print(f"wrote {name}")

    def skip(self, title, reason):
        self.skipped.append((title, reason))
        print(f"skipped {title}: {reason}")


def attitude_error(g, d, report):
    err = table(d, "attitude_error.csv")
    title = "Attitude error"
    if len(err["tick"]) == 0:
        g.skip(title, "no estimate has a truth sample of its tick")
        return
    t = err["t_s"]
    fig, axes = plt.subplots(4, 1, figsize=(10, 10), sharex=True)
    for i, axis in enumerate(AXES):
        ax = axes[i]
        bound = err[f"s3{axis}_deg"]
        ax.fill_between(t, -bound, bound, color="0.85", step="post", label="±3σ (estimate covariance)")
        ax.plot(t, err[f"e{axis}_deg"], color=AXIS_COLORS[i], lw=1.0, label=f"δθ_{axis}")
        lim = np.nanmax(np.abs(err[f"e{axis}_deg"][len(t) // 2:])) if len(t) > 1 else 0.0
        lim = max(lim, np.nanmax(bound[len(t) // 2:]) if np.isfinite(bound).any() else 0.0)
        if math.isfinite(lim) and lim > 0:
            ax.set_ylim(-2.5 * lim, 2.5 * lim)  # the settled half decides the scale; the transient may clip
        ax.set_ylabel(f"δθ_{axis} [deg]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[3].semilogy(t, np.maximum(err["angle_deg"], 1e-12), color="black", lw=1.0)
    axes[3].set_ylabel("|δθ| [deg]")
    axes[3].set_xlabel("simulated time [s]")
    axes[3].grid(True, which="both", alpha=0.3)
    a = report.get("attitude_error", {})
    axes[0].set_title(f"Attitude error δθ_B = log(q̂⁻¹ ⊗ q): final {fmt(a.get('final_deg'))}°, "
                      f"RMS {fmt(a.get('rms_deg'))}° (second half {fmt(a.get('rms_second_half_deg'))}°)")
    within = a.get("within_3sigma", [math.nan] * 3)
    g.save(fig, "attitude_error.png", title,
           "Estimate vs truth of the same tick, body axes, with the estimator's ±3σ bounds from its covariance "
           "diagonal. The y scale follows the second half of the run, so the start-up transient may be clipped "
           "(its size is in the bottom panel). Within ±3σ: " +
           ", ".join(f"{axis} {fmt(100 * w, '.1f')} %" for axis, w in zip(AXES, within)) + ".")


def pointing(g, d, report):
    truth = table(d, "truth.csv")
    title = "Pointing error"
    if "pointing" not in report:
        g.skip(title, report.get("scenario_note") or "no pointing target")
        return
    if len(truth["tick"]) == 0:
        g.skip(title, "no truth samples")
        return
    fig, ax = plt.subplots(figsize=(10, 4))
    ax.semilogy(truth["t_s"], np.maximum(truth["pointing_deg"], 1e-12), color="black", lw=1.0)
    ax.set(xlabel="simulated time [s]", ylabel="angle to target [deg]",
           title=f"Pointing error of the truth: final {fmt(report['pointing'].get('final_deg'))}°")
    ax.grid(True, which="both", alpha=0.3)
    q = report["pointing"]["target_q_RN"]
    g.save(fig, "pointing.png", title,
           f"Rotation angle between the true attitude q_BN and the scenario's target q_RN = "
           f"[{', '.join(fmt(c, '.4g') for c in q)}] (scalar last).")


def body_rates(g, d):
    truth = table(d, "truth.csv")
    est = table(d, "estimate.csv")
    title = "Body rates"
    if len(truth["tick"]) == 0 and len(est["tick"]) == 0:
        g.skip(title, "no truth and no estimate samples")
        return
    fig, axes = plt.subplots(3, 1, figsize=(10, 8), sharex=True)
    for i, axis in enumerate(AXES):
        ax = axes[i]
        ax.plot(truth["t_s"], truth[f"w{axis}"], color="black", lw=1.2, label="truth")
        ax.plot(est["t_s"], est[f"w{axis}"], color=AXIS_COLORS[i], lw=0.9, ls="--", label="estimate")
        ax.set_ylabel(f"ω_{axis} [rad/s]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8)
    axes[0].set_title("Body rates ω_BN_B")
    axes[2].set_xlabel("simulated time [s]")
    g.save(fig, "body_rates.png", title, "True body rate (qvsim/state) and the estimator's ω̂ (qvsim/estimate).")


def wheels_torques(g, d):
    truth = table(d, "truth.csv")
    cmd = table(d, "commands.csv")
    title = "Wheel momenta and torques"
    if len(truth["tick"]) == 0 and len(cmd["tick"]) == 0:
        g.skip(title, "no truth and no command samples")
        return
    fig, axes = plt.subplots(3, 1, figsize=(10, 9), sharex=True)
    for i, axis in enumerate(AXES):
        axes[0].plot(truth["t_s"], truth[f"h{axis}"], color=AXIS_COLORS[i], lw=1.0, label=f"h_{axis}")
        axes[1].step(cmd["t_s"], cmd[f"tau_{axis}"], where="post", color=AXIS_COLORS[i], lw=1.0, label=f"τ_{axis}")
    wheels = sorted((c for c in cmd if c.startswith("wheel_")), key=lambda c: int(c.split("_")[1]))
    for c in wheels:
        axes[2].step(cmd["t_s"], cmd[c], where="post", lw=1.0, label=c.replace("_", " "))
    axes[0].set(ylabel="h_wheels_B [N m s]", title="Wheel momenta (truth, body axes)")
    axes[1].set(ylabel="τ_B [N m]", title="Commanded external body torque")
    axes[2].set(ylabel="motor torque [N m]", title="Commanded wheel torques", xlabel="simulated time [s]")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(loc="upper right", fontsize=8)
    g.save(fig, "wheels_torques.png", title,
           "Wheel momenta from qvsim/state; body and wheel torques from qvsim/command, drawn as held from the "
           "tick each was computed on.")


def energy_momentum(g, d, report):
    truth = table(d, "truth.csv")
    title = "Energy and momentum"
    if len(truth["tick"]) == 0:
        g.skip(title, "no truth samples")
        return
    t = truth["t_s"]
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    axes[0, 0].plot(t, truth["energy_J"], color="tab:purple")
    axes[0, 0].set(ylabel="E [J]", title="Kinetic energy")
    axes[1, 0].plot(t, truth["energy_drift"], color="tab:purple")
    axes[1, 0].set(ylabel="(E − E₀)/E₀", xlabel="simulated time [s]", title="Energy relative to the start")
    axes[0, 1].plot(t, truth["H_norm"], color="tab:brown")
    axes[0, 1].set(ylabel="|H_N| [N m s]", title="Inertial angular momentum magnitude")
    axes[1, 1].plot(t, truth["momentum_drift"], color="tab:brown")
    axes[1, 1].set(ylabel="|H_N − H_N₀| / |H_N₀|", xlabel="simulated time [s]", title="Momentum drift")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
    e = report.get("energy_momentum", {})
    g.save(fig, "energy_momentum.png", title,
           f"From qvsim/state. Largest |energy change| {fmt(e.get('max_abs_energy_drift'), '.3e')}, largest "
           f"momentum drift {fmt(e.get('max_momentum_drift'), '.3e')}. Wheel torques are internal: H_N changes "
           "only under external torque, while E changes with the work the wheels do.")


def residuals(g, d):
    res = table(d, "residuals.csv")
    title = "Measurement residuals"
    if len(res["tick"]) == 0:
        g.skip(title, "no vector measurement has an estimate of its tick")
        return
    sensors = sorted(set(int(s) for s in res["sensor_id"]))
    fig, axes = plt.subplots(len(sensors), 1, figsize=(10, 3.2 * len(sensors)), sharex=True, squeeze=False)
    for ax, sensor in zip(axes[:, 0], sensors):
        mask = res["sensor_id"] == sensor
        t = res["t_s"][mask]
        sigma = res["sigma"][mask]
        ax.fill_between(t, -3 * sigma, 3 * sigma, color="0.88", step="mid", label="±3σ (measurement)")
        for i, axis in enumerate(AXES):
            ax.plot(t, res[f"r{axis}"][mask], ".", ms=3, color=AXIS_COLORS[i], label=f"r_{axis}")
        ax.set(ylabel="b − R(q̂)ᵀ r_N", title=f"sensor {sensor}")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper right", fontsize=8, ncol=4)
    axes[-1, 0].set_xlabel("simulated time [s]")
    g.save(fig, "residuals.png", title,
           "Each vector measurement against the estimate of its tick, body axes, in the units of r_N, with the "
           "sensor's ±3σ noise band.")


def latency(g, d, report):
    lat = rows(d, "latency.csv")
    title = "Recording latency"
    by_topic = {}
    for r in lat:
        by_topic.setdefault(r["topic"], []).append(float(r["latency_ms"]))
    if not by_topic:
        g.skip(title, "the recording has no messages")
        return
    topics = sorted(by_topic)
    cols = 2 if len(topics) > 1 else 1
    nrows = math.ceil(len(topics) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(6 * cols, 3 * nrows), squeeze=False)
    for ax, topic in zip(axes.flat, topics):
        x = np.array(by_topic[topic])
        if x.min() > 0 and x.max() > 20 * x.min():  # long tails: log-spaced bins keep the bulk visible
            ax.hist(x, bins=np.geomspace(x.min(), x.max(), 60), color="tab:gray")
            ax.set_xscale("log")
        else:  # also when a latency is ≤ 0 (clocks of different hosts)
            ax.hist(x, bins=min(60, max(5, len(x) // 5)), color="tab:gray")
        stats = report.get("topics", {}).get(topic, {})
        for key, style in (("latency_p50_ms", "-"), ("latency_p99_ms", "--")):
            if stats.get(key) is not None:
                ax.axvline(stats[key], color="black", ls=style, lw=1,
                           label=f"{key.split('_')[1]} {fmt(stats[key], '.3g')} ms")
        ax.set(title=f"{topic} ({len(x)})", xlabel="log − publish time [ms]", ylabel="messages")
        ax.set_yscale("log")
        ax.legend(fontsize=8)
        ax.grid(True, alpha=0.3)
    for ax in list(axes.flat)[len(topics):]:
        ax.set_visible(False)
    g.save(fig, "latency.png", title,
           "Per topic: MCAP log time (recorder receipt) minus publish time (the sample's wall-clock stamp), "
           "with the median and 99th percentile.")


def timeline(g, d):
    events = rows(d, "events.csv")
    faults = rows(d, "faults.csv")
    title = "Events and faults"
    if not events and not faults:
        g.skip(title, "no samples on qvsim/event or qvsim/fault")
        return
    lanes = sorted(set(e["source"] for e in events)) + (["fault commands"] if faults else [])
    markers = {"info": "o", "mode_change": "s", "fault": "X", "error": "D", "resumed": "^"}
    colors = {"info": "tab:blue", "warning": "tab:orange", "error": "tab:red", "fatal": "black"}
    fig, ax = plt.subplots(figsize=(11, 1.2 + 0.6 * len(lanes)))
    seen = set()
    for e in events:
        label = f"{e['kind']} / {e['severity']}"
        ax.scatter(float(e["t_s"]), lanes.index(e["source"]), marker=markers.get(e["kind"], "o"),
                   color=colors.get(e["severity"], "tab:gray"), s=50, label=None if label in seen else label,
                   zorder=3)
        seen.add(label)
    for f in faults:
        label = f"fault command ({f['kind']})"
        ax.scatter(float(f["t_s"]), lanes.index("fault commands"), marker="v", color="tab:red", s=60,
                   label=None if label in seen else label, zorder=3)
        seen.add(label)
    ax.set_yticks(range(len(lanes)))
    ax.set_yticklabels(lanes)
    ax.set_ylim(-0.7, len(lanes) - 0.3)
    ax.set(xlabel="simulated time [s]", title=f"Timeline: {len(events)} events, {len(faults)} fault commands")
    ax.grid(True, axis="x", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    g.save(fig, "timeline.png", title,
           "Events (qvsim/event) per source, marker by kind and colour by severity; fault commands (qvsim/fault). "
           "The full list with texts is in events.csv, faults.csv and summary.md.")


def key_figures_html(report):
    a = report.get("attitude_error", {})
    p = report.get("pointing", {})
    e = report.get("energy_momentum", {})
    items = [
        ("recording", f"{report['file']} ({report['file_bytes']} bytes, {report['chunks']} chunks)"),
        ("duration", f"{fmt(report['duration_sim_s'], '.6g')} s simulated, ticks {report['first_tick']}.."
                     f"{report['last_tick']} ({report['ticks']} truth ticks), "
                     f"{fmt(report['duration_wall_s'], '.4g')} s recorder time"),
        ("messages", f"{report['messages']} ({report['rejected']} left out: decode failures or invalid)"),
        ("attitude error", f"final {fmt(a.get('final_deg'))}°, RMS {fmt(a.get('rms_deg'))}° (second half "
                           f"{fmt(a.get('rms_second_half_deg'))}°), max {fmt(a.get('max_deg'))}°, "
                           f"{a.get('matched', 0)} matched estimates" if a else "no matched estimates"),
        ("pointing error", f"final {fmt(p.get('final_deg'))}°" if p else report.get("scenario_note", "n/a")),
        ("energy / momentum", f"largest |ΔE/E₀| {fmt(e.get('max_abs_energy_drift'), '.3e')}, largest "
                              f"|ΔH_N|/|H_N₀| {fmt(e.get('max_momentum_drift'), '.3e')}"),
        ("events", f"{report['events']} events, {report['faults']} fault commands"),
        ("scenario", report.get("scenario_source") or "none"),
    ]
    return "<table>" + "".join(f"<tr><th>{html.escape(k)}</th><td>{html.escape(str(v))}</td></tr>"
                               for k, v in items) + "</table>"


def topics_html(report):
    head = ["topic", "type", "messages", "kept", "decode failures", "invalid", "rate sim [Hz]", "rate wall [Hz]",
            "seq gaps", "latency p50 [ms]", "p99 [ms]", "max [ms]"]
    keys = ["schema", "messages", "kept", "decode_failures", "invalid", "rate_sim_hz", "rate_wall_hz",
            "sequence_gaps", "latency_p50_ms", "latency_p99_ms", "latency_max_ms"]
    out = "<table><tr>" + "".join(f"<th>{h}</th>" for h in head) + "</tr>"
    for topic, t in report.get("topics", {}).items():
        cells = [topic] + [fmt(t.get(k)) if isinstance(t.get(k), float) or t.get(k) is None else str(t.get(k))
                           for k in keys]
        out += "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in cells) + "</tr>"
    return out + "</table>"


def write_index(d, report, g):
    warning = report.get("incomplete_warning", "")
    banner = (f'<div class="warn"><b>WARNING: {html.escape(warning)}.</b></div>' if warning else "")
    figures = "".join(
        f'<figure><h3>{html.escape(title)}</h3><img src="{name}" alt="{html.escape(title)}">'
        f"<figcaption>{html.escape(caption)}</figcaption></figure>" for name, title, caption in g.drawn)
    skipped = ("<h2>Not drawn</h2><ul>" + "".join(f"<li>{html.escape(t)}: {html.escape(r)}</li>"
                                                   for t, r in g.skipped) + "</ul>") if g.skipped else ""
    files = ["summary.md", "report.json", "truth.csv", "estimate.csv", "attitude_error.csv", "commands.csv",
             "residuals.csv", "latency.csv", "events.csv", "faults.csv", "fault_recovery.csv"]
    links = " · ".join(f'<a href="{f}">{f}</a>' for f in files)
    page = f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>qvsim report: {html.escape(report['input'])}</title>
<style>
body {{ font-family: sans-serif; margin: 2em; max-width: 1300px; }}
table {{ border-collapse: collapse; margin-bottom: 1.5em; }}
th, td {{ border: 1px solid #ccc; padding: 3px 8px; text-align: left; font-size: 90%; }}
.warn {{ background: #fdd; border: 2px solid #c00; padding: 1em; margin-bottom: 1.5em; }}
figure {{ margin: 0 0 2.5em 0; }} img {{ max-width: 100%; }} figcaption {{ color: #444; max-width: 1000px; }}
</style></head><body>
<h1>qvsim report: {html.escape(report['input'])}</h1>
{banner}
<h2>Key figures</h2>{key_figures_html(report)}
<h2>Topics</h2>{topics_html(report)}
<h2>Plots</h2>{figures}
{skipped}
<p>Files: {links}</p>
</body></html>
"""
    tmp = os.path.join(d, "index.html.tmp")
    with open(tmp, "w") as f:
        f.write(page)
    os.replace(tmp, os.path.join(d, "index.html"))  # a crash above leaves no index.html at all
    print("wrote index.html")


def main(d):
    with open(os.path.join(d, "report.json")) as f:
        report = json.load(f)
    g = Gallery(d)
    attitude_error(g, d, report)
    pointing(g, d, report)
    body_rates(g, d)
    wheels_torques(g, d)
    energy_momentum(g, d, report)
    residuals(g, d)
    latency(g, d, report)
    timeline(g, d)
    write_index(d, report, g)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit("usage: report_plots.py DIR")
    main(sys.argv[1])
