"""Figures of the study. `plot_*` take plain data and return a Figure; `write_figures`
selects the data and saves PNG and PDF.

Public names: plot_cot, plot_torso, plot_gait_diagram, plot_duty_period, write_figures.
"""

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from gallop.robot import FEET  # noqa: E402

FLIGHT_COLOURS = {"G0": "tab:blue", "GG": "tab:orange", "GE": "tab:green", "G2": "tab:red"}
STYLE_LINES = {"R": "-", "T": "--"}


def _axes(ax, **kw):
    if ax is None:
        fig, ax = plt.subplots(**kw)
        return fig, ax
    return ax.figure, ax


def plot_cot(table, ax=None):
    """CoT vs speed of every gait: rotary solid, transverse dashed, colour by flights."""
    fig, ax = _axes(ax, figsize=(7, 4.5))
    ok = table[table.success]
    for gait, rows in ok.groupby("gait"):
        rows = rows.sort_values("speed")
        ax.plot(rows.speed, rows.cot, STYLE_LINES[rows["style"].iloc[0]],
                color=FLIGHT_COLOURS[rows["flights"].iloc[0]], marker=".", label=gait)
    ax.set_xlabel("forward speed (m/s)")
    ax.set_ylabel("cost of transport (-)")
    ax.grid(alpha=0.3)
    ax.legend(ncol=2, fontsize=8)
    return fig


def plot_torso(solutions, speed):
    """Torso roll, pitch, yaw (deg) over one normalised stride; `solutions`: gait -> dict."""
    # one y scale per row, so the flight classes compare at a glance
    fig, axes = plt.subplots(3, 4, figsize=(12, 7), sharex=True, sharey="row", squeeze=False)
    for col, flights in enumerate(FLIGHT_COLOURS):
        for gait, sol in solutions.items():
            if gait[1:3] != flights:
                continue
            phase = (sol["t"] - sol["t"][0]) / (sol["t"][-1] - sol["t"][0])
            for row, (k, name) in enumerate(((5, "roll"), (4, "pitch"), (3, "yaw"))):
                axes[row, col].plot(phase, np.degrees(sol["q"][:, k]), STYLE_LINES[gait[0]],
                                    color=FLIGHT_COLOURS[flights], label=gait)
        axes[0, col].set_title(f"{flights} at {speed:.1f} m/s")
        axes[-1, col].set_xlabel("stride phase (-)")
        if axes[0, col].get_legend_handles_labels()[0]:
            axes[0, col].legend(fontsize=8)
        else:  # an empty panel says why, rather than look like a plotting fault
            axes[0, col].text(0.5, 0.5, "no converged solution", ha="center", va="center",
                              transform=axes[0, col].transAxes, fontsize=9)
    for row, name in enumerate(("roll", "pitch", "yaw")):
        axes[row, 0].set_ylabel(f"{name} (deg)")
    fig.tight_layout()
    return fig


def plot_gait_diagram(footfall, title, ax=None):
    """Hildebrand-style footfall bars from a (4, 2) footfall (stride fractions)."""
    fig, ax = _axes(ax, figsize=(6, 2.2))
    for j, foot in enumerate(FEET):
        td, lo = footfall[j]
        spans = [(td, lo - td)] if lo >= td else [(td, 1 - td), (0, lo)]
        ax.broken_barh(spans, (j - 0.35, 0.7), color="0.2")
    ax.set_yticks(range(4), FEET)
    ax.set_ylim(3.6, -0.6)
    ax.set_xlim(0, 1)
    ax.set_xlabel("stride fraction from FR touchdown (-)")
    ax.set_title(title)
    return fig


def plot_duty_period(table, ax=None):
    """Duty factor and stride period vs speed."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    ok = table[table.success]
    for gait, rows in ok.groupby("gait"):
        rows = rows.sort_values("speed")
        kw = dict(color=FLIGHT_COLOURS[rows["flights"].iloc[0]], label=gait, marker=".")
        axes[0].plot(rows.speed, rows.duty_factor, STYLE_LINES[rows["style"].iloc[0]], **kw)
        axes[1].plot(rows.speed, rows.stride_period, STYLE_LINES[rows["style"].iloc[0]], **kw)
    axes[0].set_ylabel("mean duty factor (-)")
    axes[1].set_ylabel("stride period (s)")
    for a in axes:
        a.set_xlabel("forward speed (m/s)")
        a.grid(alpha=0.3)
    axes[1].legend(ncol=2, fontsize=8)
    return fig


def _save(fig, outdir, name):
    for ext in ("png", "pdf"):
        fig.savefig(Path(outdir) / f"{name}.{ext}", dpi=150, bbox_inches="tight")
    plt.close(fig)


def _nearest(table, speed):
    """Per gait, the converged row nearest `speed` (within 0.051 m/s), or none."""
    ok = table[table.success & ((table.speed - speed).abs() < 0.051)]
    return {g: rows.iloc[0] for g, rows in ok.groupby("gait")}


def write_figures(table_path, solution_paths, outdir, config):
    """cot_vs_speed, torso_motion, gait_diagrams, duty_period (PNG and PDF) in `outdir`."""
    from gallop.storage import read_solution

    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    table = pd.read_csv(table_path)
    by_name = {(Path(p).parent.name, Path(p).name): p for p in solution_paths}
    def load(gait, speed):  # noqa: E306
        return read_solution(by_name[(gait, f"v{speed:.2f}.h5")])
    _save(plot_cot(table), outdir, "cot_vs_speed")
    torso_speed = config["validation"]["torso_speed"]
    torso = {g: load(g, r.speed) for g, r in _nearest(table, torso_speed).items()}
    _save(plot_torso(torso, torso_speed), outdir, "torso_motion")
    diag_speed = config["validation"]["diagram_speed"]
    rows = _nearest(table, diag_speed)
    fig, axes = plt.subplots(max(len(rows), 1), 1, figsize=(6, 1.8 * max(len(rows), 1)), squeeze=False)
    for ax, (g, r) in zip(axes[:, 0], rows.items()):
        plot_gait_diagram(load(g, r.speed)["footfall"], f"{g} at {r.speed:.2f} m/s", ax=ax)
    fig.tight_layout()
    _save(fig, outdir, "gait_diagrams")
    _save(plot_duty_period(table), outdir, "duty_period")
