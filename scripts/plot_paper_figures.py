#!/usr/bin/python3
"""Draws the paper's figures 4-14 (GSND against GSLD) from the CSV files that
gearrattle-reproduce writes, into PNG files.

usage: plot_paper_figures.py DATA_DIR OUT_DIR
"""
import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

LAWS = {"nonlinear": ("GSND", "tab:red"), "linear": ("GSLD", "tab:blue")}


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def column(rows, key, scale=1.0):
    return [float(r[key]) * scale for r in rows]


def orbit_figure(data, out, alpha):
    """One steady period: DTE, acceleration, damping force, stiffness force (figs 4-10)."""
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    panels = [("x_m", "DTE x (um)", 1e6), ("a_m_s2", "acceleration (m/s^2)", 1.0),
              ("damping_force_n", "damping force (N)", 1.0),
              ("stiffness_force_n", "stiffness force (N)", 1.0)]
    for law, (label, colour) in LAWS.items():
        rows = read(data / f"orbit_{law}_{alpha:g}.csv")
        t = column(rows, "t_s", 1e3)
        for ax, (key, name, scale) in zip(axes.flat, panels):
            ax.plot(t, column(rows, key, scale), color=colour, lw=0.8, label=label)
            ax.set_ylabel(name)
    for ax in axes[1]:
        ax.set_xlabel("time in the steady period (ms)")
    axes[0][0].legend()
    fig.suptitle(f"One steady period, alpha = {alpha:g}, F_m = 600 N, 20 Hz")
    fig.tight_layout()
    fig.savefig(out / f"orbit_alpha_{alpha:g}.png", dpi=110)
    plt.close(fig)


def envelope_figure(data, out, alpha):
    """Envelopes: the sequences of local maxima of x and of a (figs 5 and 8)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for law, (label, colour) in LAWS.items():
        rows = read(data / f"envelope_{law}_{alpha:g}.csv")
        for ax, quantity, scale in ((axes[0], "x_m", 1e6), (axes[1], "a_m_s2", 1.0)):
            for is_max, style in (("1", "-"), ("0", "--")):
                pts = [r for r in rows if r["quantity"] == quantity and r["is_maximum"] == is_max]
                ax.plot(column(pts, "t_s", 1e3), column(pts, "value", scale), style,
                        color=colour, lw=0.8,
                        label=f"{label} {'maxima' if is_max == '1' else 'minima'}")
    axes[0].set_ylabel("DTE envelope (um)")
    axes[1].set_ylabel("acceleration envelope (m/s^2)")
    for ax in axes:
        ax.set_xlabel("time in the steady period (ms)")
    axes[0].legend(fontsize=7)
    fig.suptitle(f"Envelopes of DTE and acceleration, alpha = {alpha:g}")
    fig.tight_layout()
    fig.savefig(out / f"envelope_alpha_{alpha:g}.png", dpi=110)
    plt.close(fig)


def sweep_figure(data, out, file, key, xlabel, title, logx=False):
    """Max and min of DTE and acceleration over a parameter (figs 11-14)."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    rows = read(data / file)
    for law, (label, colour) in LAWS.items():
        pts = [r for r in rows if r["damping"] == law]
        x = column(pts, key)
        axes[0].plot(x, column(pts, "x_max_m", 1e6), color=colour, lw=1, label=f"{label} max")
        axes[0].plot(x, column(pts, "x_min_m", 1e6), "--", color=colour, lw=1, label=f"{label} min")
        axes[1].plot(x, column(pts, "a_max_m_s2"), color=colour, lw=1, label=f"{label} max")
        axes[1].plot(x, column(pts, "a_min_m_s2"), "--", color=colour, lw=1, label=f"{label} min")
    axes[0].set_ylabel("DTE (um)")
    axes[1].set_ylabel("acceleration (m/s^2)")
    for ax in axes:
        ax.set_xlabel(xlabel)
        if logx:
            ax.set_xscale("log")
    axes[0].legend(fontsize=7)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(out / file.replace(".csv", ".png"), dpi=110)
    plt.close(fig)


def main():
    data, out = Path(sys.argv[1]), Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    for alpha in (0.5, 0.996, 2.0):
        orbit_figure(data, out, alpha)
        envelope_figure(data, out, alpha)
    sweep_figure(data, out, "sweep_load_ratio.csv", "load_ratio", "load ratio alpha",
                 "Steady extremes over alpha (fig. 11), F_m = 600 N")
    sweep_figure(data, out, "sweep_mean_force.csv", "mean_force_n", "mean force F_m (N)",
                 "Steady extremes over the load (fig. 12), alpha = 0.5")
    sweep_figure(data, out, "sweep_mesh_stiffness.csv", "mesh_stiffness_n_per_m",
                 "mesh stiffness k_m (N/m)", "Steady extremes over k_m (fig. 13), alpha = 0.5",
                 logx=True)
    sweep_figure(data, out, "sweep_damping_ratio.csv", "damping_ratio", "damping ratio zeta",
                 "Steady extremes over zeta (fig. 14), alpha = 0.5")
    print(f"figures written to {out}")


if __name__ == "__main__":
    main()
