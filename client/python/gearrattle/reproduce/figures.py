"""The paper's figures drawn from the CSV files paper.py's numbers were written to, so
that every PNG shows exactly the data beside it. Paper units: um, m/s^2, N; time in ms."""

import matplotlib

matplotlib.use("Agg")  # files only; no display is needed or expected
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gearrattle.reproduce.csv_tables import read_columns  # noqa: E402

STYLE = {"nonlinear": ("GSND (damping in contact only)", "tab:red", "-"),
         "linear": ("GSLD (damping always)", "tab:blue", "--")}
STATUS_COLOURS = {"double_sided": ("double-sided impact", "#f4cccc"),
                  "single_sided_driving": ("single-sided impact", "#fff2cc"),
                  "non_impact": ("non-impact", "#d9ead3")}
DPI = 90
UM = 1e6
MS = 1e3


def _save(fig, path):
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _rows(table, **conditions):
    mask = np.ones(len(next(iter(table.values()))), dtype=bool)
    for name, value in conditions.items():
        mask &= table[name] == value
    return {name: values[mask] for name, values in table.items()}


def _backlash_band(ax, half_backlash_um):
    ax.axhspan(-half_backlash_um, half_backlash_um, color="0.92", zorder=0,
               label="backlash |x| < b")


def _last_cluster_window(times, t_end):
    """(start, end) in s around the last cluster of `times` (gaps under 2 ms joined),
    widened to show its approach and decay; None when there are no times."""
    if times.size == 0:
        return None
    breaks = np.nonzero(np.diff(times) > 2e-3)[0]
    first = times[breaks[-1] + 1] if breaks.size else times[0]
    return max(first - 1e-3, 0.0), min(times[-1] + 2.5e-3, t_end)


def _rattle_window(table):
    """The window of GSND's last bounce train (its free-flight samples); None when the
    teeth never separate."""
    gsnd = _rows(table, damping="nonlinear")
    return _last_cluster_window(gsnd["t_s"][gsnd["region"] == 0], gsnd["t_s"].max())


def _time_figure(table, png_path, panels, title, half_backlash_m=None):
    """Panels (column, scale, y label) against time for both laws over the steady period,
    with a zoom column on the last bounce train when there is one."""
    window = _rattle_window(table)
    columns = 2 if window else 1
    fig, axes = plt.subplots(len(panels), columns, figsize=(8 + 4.5 * (columns - 1), 6.2),
                             sharex="col", squeeze=False,
                             gridspec_kw={"width_ratios": [2, 1.1][:columns]})
    for row, (column, scale, label) in enumerate(panels):
        for col in range(columns):
            ax = axes[row][col]
            if column == "x_m" and half_backlash_m is not None:
                _backlash_band(ax, half_backlash_m * UM)
            for law, (name, colour, dash) in STYLE.items():
                rows = _rows(table, damping=law)
                ax.plot(rows["t_s"] * MS, rows[column] * scale, color=colour, ls=dash,
                        lw=0.8 if col == 0 else 1.0, label=name)
            if col == 1:
                ax.set_xlim(window[0] * MS, window[1] * MS)
                ax.set_title("zoom: the last bounce train" if row == 0 else "", fontsize=9)
            else:
                ax.set_ylabel(label)
        axes[row][0].legend(loc="best", fontsize=7)
    for col in range(columns):
        axes[-1][col].set_xlabel("time in the steady period (ms)")
    fig.suptitle(title)
    fig.tight_layout()
    _save(fig, png_path)


def orbit_figure(csv_path, png_path, alpha, figure_number, half_backlash_m):
    """Figs. 4, 7, 10: one steady period of DTE and acceleration, GSND against GSLD."""
    _time_figure(read_columns(csv_path), png_path,
                 (("x_m", UM, "DTE x (um)"), ("a_m_s2", 1.0, "acceleration x'' (m/s^2)")),
                 f"Fig. {figure_number}: one steady period, alpha = {alpha:g}, F_m = 600 N, "
                 f"20 Hz", half_backlash_m)


def forces_figure(csv_path, png_path, alpha, figure_number):
    """Figs. 6, 9: damping force f_c x' and stiffness force k_m f_k(x) against time."""
    _time_figure(read_columns(csv_path), png_path,
                 (("damping_force_n", 1.0, "damping force f_c(x) x' (N)"),
                  ("stiffness_force_n", 1.0, "stiffness force k_m f_k(x) (N)")),
                 f"Fig. {figure_number}: mesh forces over one steady period, "
                 f"alpha = {alpha:g}, F_m = 600 N")


def envelope_figure(csv_path, png_path, alpha, figure_number, half_backlash_m, period_s):
    """Figs. 5, 8: the upper and lower envelopes (local maxima, local minima) of DTE and
    acceleration over one steady period, with a zoom on the last bounce train."""
    table = read_columns(csv_path)
    gsnd_x = _rows(table, damping="nonlinear", quantity="x_m")
    window = _last_cluster_window(gsnd_x["t_s"], period_s)
    fig, axes = plt.subplots(2, 2, figsize=(12.5, 6.2), sharex="col",
                             gridspec_kw={"width_ratios": [2, 1.1]})
    panels = (("x_m", UM, "DTE envelope (um)"), ("a_m_s2", 1.0, "acceleration envelope (m/s^2)"))
    for row, (quantity, scale, label) in enumerate(panels):
        for col in range(2):
            ax = axes[row][col]
            if quantity == "x_m":
                _backlash_band(ax, half_backlash_m * UM)
            for law, (name, colour, _) in STYLE.items():
                filled = law == "nonlinear"
                rows = _rows(table, damping=law, quantity=quantity)
                for is_maximum, part, marker in ((1.0, "maxima", "^"), (0.0, "minima", "v")):
                    mask = rows["is_maximum"] == is_maximum
                    # Markers, not lines: consecutive extrema can be half a period apart,
                    # and a line between them would draw a response that is not there.
                    ax.plot(rows["t_s"][mask] * MS, rows["value"][mask] * scale, ls="none",
                            marker=marker, ms=4 if filled else 5, color=colour,
                            markerfacecolor=colour if filled else "none",
                            markeredgewidth=0.8, label=f"{name}: local {part}")
        axes[row][0].set_ylabel(label)
        axes[row][0].set_xlim(0.0, period_s * MS)
        axes[row][1].set_xlim(window[0] * MS, window[1] * MS)
        axes[row][0].legend(loc="best", fontsize=7)
    axes[0][1].set_title("zoom: the last bounce train", fontsize=9)
    for col in range(2):
        axes[1][col].set_xlabel("time in the steady period (ms)")
    fig.suptitle(f"Fig. {figure_number}: envelopes of DTE and acceleration, alpha = {alpha:g}, "
                 f"F_m = 600 N")
    fig.tight_layout()
    _save(fig, png_path)


def _status_bands(ax, low, high, double_to_single, single_to_non_impact):
    """Shades GSND's status regions, bounded by its bisected thresholds (not by the sweep's
    grid, whose step would blur them; the tests check the sweep's statuses against them)."""
    for start, end, status in ((low, double_to_single, "double_sided"),
                               (double_to_single, single_to_non_impact, "single_sided_driving"),
                               (single_to_non_impact, high, "non_impact")):
        label, colour = STATUS_COLOURS[status]
        ax.axvspan(start, end, color=colour, zorder=0, label=f"GSND: {label}")


def _extremes(ax, rows, parameter, key_max, key_min, scale):
    """Max (solid) and min (dotted) of one quantity against the swept input, both laws."""
    for law, (label, colour, _) in STYLE.items():
        part = _rows(rows, damping=law)
        x = part[parameter]
        ax.plot(x, part[key_max] * scale, color=colour, ls="-", lw=1.1, label=f"{label} max")
        ax.plot(x, part[key_min] * scale, color=colour, ls=":", lw=1.3, label=f"{label} min")


def load_ratio_figure(csv_path, thresholds_path, png_path, frequency_hz=20.0):
    """Fig. 11: max and min DTE and acceleration against alpha, GSND's status bands, and
    both thresholds (GSND; GSLD's double-sided one too), with a zoom on 0.98-1.003."""
    table = read_columns(csv_path)
    limits = _rows(read_columns(thresholds_path), frequency_hz=frequency_hz)
    gsnd_limits = _rows(limits, damping="nonlinear")
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    zoom = (0.98, 1.003)
    for column, (key_max, key_min, scale, unit) in enumerate(
            (("x_max_m", "x_min_m", UM, "DTE x (um)"),
             ("a_max_m_s2", "a_min_m_s2", 1.0, "acceleration x'' (m/s^2)"))):
        for row in range(2):
            ax = axes[row][column]
            _status_bands(ax, 0.0, 2.0, gsnd_limits["alpha_double_to_single"][0],
                          gsnd_limits["alpha_single_to_non_impact"][0])
            _extremes(ax, table, "load_ratio", key_max, key_min, scale)
            for law, style in (("nonlinear", "-."), ("linear", (0, (1, 3)))):
                line = _rows(limits, damping=law)
                if len(line["damping"]) == 0:
                    continue
                name = STYLE[law][0].split(" ")[0]
                ax.axvline(line["alpha_double_to_single"][0], color="k", ls=style, lw=1.0,
                           label=f"{name} double -> single: "
                                 f"{line['alpha_double_to_single'][0]:.6f}")
                if law == "nonlinear":
                    ax.axvline(line["alpha_single_to_non_impact"][0], color="tab:green",
                               ls="--", lw=1.0,
                               label=f"single -> non-impact: "
                                     f"{line['alpha_single_to_non_impact'][0]:.7f} = H(r)")
            ax.set_ylabel(unit)
            ax.set_xlabel("load ratio alpha = F_m / F_p")
            if row == 1:
                ax.set_xlim(*zoom)
                inside = (table["load_ratio"] >= zoom[0]) & (table["load_ratio"] <= zoom[1])
                values = np.concatenate([table[key_max][inside], table[key_min][inside]]) * scale
                margin = 0.05 * (values.max() - values.min())
                ax.set_ylim(values.min() - margin, values.max() + margin)
                ax.set_title(f"zoom: alpha {zoom[0]} to {zoom[1]}", fontsize=9)
            else:
                ax.set_xlim(table["load_ratio"].min(), table["load_ratio"].max())
    handles, labels = axes[1][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=3, fontsize=8)
    fig.suptitle("Fig. 11: extremes of the steady orbit against alpha (F_m = 600 N, 20 Hz)")
    fig.tight_layout(rect=(0, 0.1, 1, 0.97))
    _save(fig, png_path)


def parameter_figure(csv_path, png_path, parameter, axis_label, figure_number,
                     extra_panel=None):
    """Figs. 12-14: max and min DTE and acceleration against one input, both laws.
    extra_panel: (column, label) of a further quantity to draw per law (fig. 13)."""
    table = read_columns(csv_path)
    panels = 3 if extra_panel else 2
    fig, axes = plt.subplots(1, panels, figsize=(5.2 * panels, 4.6))
    _extremes(axes[0], table, parameter, "x_max_m", "x_min_m", UM)
    axes[0].set_ylabel("DTE x (um)")
    _extremes(axes[1], table, parameter, "a_max_m_s2", "a_min_m_s2", 1.0)
    axes[1].set_ylabel("acceleration x'' (m/s^2)")
    if extra_panel:
        column, label = extra_panel
        _extremes(axes[2], table, parameter, column + "_max", column + "_min", 1.0)
        axes[2].set_ylabel(label)
    for ax in axes:
        ax.set_xlabel(axis_label)
        ax.grid(True, lw=0.3)
    axes[0].legend(loc="best", fontsize=7)
    fig.suptitle(f"Fig. {figure_number}: extremes of the steady orbit against {axis_label} "
                 f"(alpha = 0.5, 20 Hz)")
    fig.tight_layout()
    _save(fig, png_path)


def thresholds_figure(csv_path, png_path):
    """The two status thresholds in alpha against the excitation frequency."""
    table = read_columns(csv_path)
    fig, ax = plt.subplots(figsize=(7.5, 4.8))
    for law, (label, colour, dash) in STYLE.items():
        rows = _rows(table, damping=law)
        ax.plot(rows["frequency_hz"], rows["alpha_double_to_single"], color=colour, ls=dash,
                marker="o", ms=4, label=f"{label}: double -> single-sided")
    rows = _rows(table, damping="nonlinear")
    ax.plot(rows["frequency_hz"], rows["alpha_single_to_non_impact"], color="tab:green",
            marker="s", ms=4, label="single-sided -> non-impact (both laws)")
    ax.plot(rows["frequency_hz"], rows["linear_amplification"], color="k", ls=":", lw=1.2,
            label="H(r) = 1 / sqrt((1 - r^2)^2 + (2 zeta r)^2)")
    ax.set_xscale("log")
    # A frequency whose bisection met a response that never settled has no threshold
    # (NaN, a gap in its line): say so on the figure rather than leave a silent hole.
    unclaimed = sorted({f for f, t in zip(table["frequency_hz"], table["alpha_double_to_single"])
                        if not np.isfinite(t)})
    if unclaimed:
        ax.text(0.02, 0.04, "no double-sided threshold at " +
                ", ".join(f"{f:g}" for f in unclaimed) +
                " Hz: non-periodic responses among the probes", transform=ax.transAxes,
                fontsize=7)
    ax.set_xlabel("excitation frequency (Hz)")
    ax.set_ylabel("threshold load ratio alpha")
    ax.grid(True, which="both", lw=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("Status thresholds against excitation frequency (F_m = 600 N)")
    fig.tight_layout()
    _save(fig, png_path)
