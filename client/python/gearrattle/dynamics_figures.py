"""python3 -m gearrattle.dynamics_figures --address HOST:PORT [--out DIR]

Against a running gearrattle-server: computes the figures of docs/dynamics.md through
the service (continuation, brute-force sweeps, bifurcation diagrams, Lyapunov exponents
and a basin of attraction), writes each table as CSV under DIR/ and draws each PNG from
its CSV; prints the fold frequencies and the attractors along the load ratio at 1 kHz.
--plot-only redraws the PNGs from the CSVs already there, without a server.
"""

import sys
import time

import matplotlib

matplotlib.use("Agg")  # files only
import matplotlib.colors  # noqa: E402
import matplotlib.patches  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gearrattle.figure_script import run_figure_script  # noqa: E402
from gearrattle.reproduce.csv_tables import read_columns, write_columns  # noqa: E402

UM = 1e6
DPI = 90
GSLD5 = {"damping": "linear", "load_ratio": 5.0}
VERDICT_COLOURS = {"periodic": "tab:blue", "quasi_periodic": "tab:green",
                   "chaotic": "tab:red", "not_settled": "0.6"}
# The alpha axis at 1 kHz (GSND): the load ratios of the note's table.
ALPHA_TABLE = [round(0.1 + 0.05 * i, 2) for i in range(23)]
# The basin: GSLD alpha 5 at 5400 Hz, between its folds (two attractors and a saddle).
BASIN_FREQUENCY_HZ = 5400.0
BASIN_STEPS = 61


# -- computing (through the service) -------------------------------------------------

def frequency_response(client, out):
    branch = client.continuation("frequency_hz", 2000, 9000, max_points=400,
                                 samples_per_period=256, **GSLD5)
    write_columns(out / "frc_gsld_alpha5_branch.csv",
                  {key: branch[key] for key in ("value", "x_max_m", "x_min_m", "stable",
                                                "multiplicity")} |
                  {"event": branch["event"]})
    sweeps = {"value": [], "x_max_m": [], "direction": []}
    for direction in ("forward", "backward"):
        sweep = client.sweep_arrays("frequency_hz", from_=2000, to=9000, steps=141,
                                    continuation=direction, samples_per_period=256, **GSLD5)
        sweeps["value"] += list(sweep["value"])
        sweeps["x_max_m"] += list(sweep["x_max_m"])
        sweeps["direction"] += [direction] * len(sweep["value"])
    write_columns(out / "frc_gsld_alpha5_sweeps.csv", sweeps)
    folds = [float(v) for v, e in zip(branch["value"], branch["event"]) if e == "fold"]
    return {"folds_hz": folds, "branch_points": int(len(branch["value"])),
            "branch_end": branch["summary"]["end"]}


def diagram(client, out, stem, param, from_, to, steps, **inputs):
    arrays = client.bifurcation_arrays(param, from_=from_, to=to, steps=steps, direction="up",
                                       **inputs)
    strobe = arrays["strobe_x_m"]
    columns = {"value": np.repeat(arrays["value"], strobe.shape[1]),
               "strobe_x_m": strobe.ravel(),
               "verdict": np.repeat(arrays["verdict"], strobe.shape[1])}
    write_columns(out / f"{stem}_strobe.csv", columns)
    write_columns(out / f"{stem}_exponent.csv",
                  {key: arrays[key] for key in ("value", "lyapunov_max", "verdict")})


def alpha_table(client, out):
    rows = {"load_ratio": [], "verdict": [], "multiplicity": [], "lambda_1_per_s": [],
            "lambda_2_per_s": [], "uncertainty_1_per_s": [], "contact_fraction": []}
    for alpha in ALPHA_TABLE:
        r = client.lyapunov(frequency_hz=1000, load_ratio=alpha)  # 10^4 periods after 10^3
        rows["load_ratio"].append(alpha)
        rows["verdict"].append(r["verdict"])
        rows["multiplicity"].append(r["multiplicity"] or 0)
        rows["lambda_1_per_s"].append(float(r["exponents"][0]))
        rows["lambda_2_per_s"].append(float(r["exponents"][1]))
        rows["uncertainty_1_per_s"].append(float(r["exponent_uncertainty"][0]))
        rows["contact_fraction"].append(r["contact_fraction"])
    write_columns(out / "alpha_1khz_lyapunov.csv", rows)
    return rows


def basin(client, out):
    """Each initial state of a grid labelled by the attractor it settles on (its strobe
    point, to 1e-12 m), plus the attractors and the saddle between them."""
    inputs = dict(GSLD5, frequency_hz=BASIN_FREQUENCY_HZ, samples_per_period=16)
    points = list(client.sweep("x0_m", from_=0.0, to=1e-4, steps=BASIN_STEPS,
                               outer_param="v0_m_s", outer_from=-1.0, outer_to=1.0,
                               outer_steps=BASIN_STEPS, **inputs))
    attractors, label = {}, {}
    for p in sorted(points, key=lambda p: p["index"]):
        if not p["valid"] or not p["converged"]:
            label[p["index"]] = -1
            continue
        key = (p["multiplicity"], round(min(p["strobe_cycle_x_m"]) / 1e-12))
        if key not in attractors:
            attractors[key] = (len(attractors), p["strobe_x_m"], p["strobe_v_m_s"])
        label[p["index"]] = attractors[key][0]
    rows = sorted(points, key=lambda p: p["index"])
    write_columns(out / "basin_gsld_alpha5_5400hz.csv",
                  {"x0_m": [p["value"] for p in rows], "v0_m_s": [p["outer_value"] for p in rows],
                   "attractor": [label[p["index"]] for p in rows]})
    saddle = client.periodic_orbit(x0_m=4.88e-5, v0_m_s=0.012, **inputs)
    marks = [{"kind": "attractor", "x_m": x, "v_m_s": v} for _, x, v in attractors.values()]
    marks.append({"kind": "saddle", "x_m": saddle["strobe_x_m"], "v_m_s": saddle["strobe_v_m_s"]})
    write_columns(out / "basin_gsld_alpha5_5400hz_marks.csv",
                  {key: [m[key] for m in marks] for key in ("kind", "x_m", "v_m_s")})
    return len(attractors)


def compute(client, out, log):
    summary = {"server": client.address}
    started = time.monotonic()
    summary["frequency_response"] = frequency_response(client, out)
    log(f"frequency response: folds at {summary['frequency_response']['folds_hz']} Hz")
    diagram(client, out, "diagram_frequency_defaults", "frequency_hz", 500, 8000, 376)
    log("bifurcation diagram over frequency: done")
    diagram(client, out, "diagram_alpha_1khz", "load_ratio", 0.1, 1.2, 221, frequency_hz=1000)
    log("bifurcation diagram over the load ratio: done")
    summary["alpha_table"] = alpha_table(client, out)
    summary["basin_attractors"] = basin(client, out)
    log(f"basin: {summary['basin_attractors']} attractors")
    summary["wall_time_s"] = time.monotonic() - started
    return summary


# -- drawing (from the CSVs) ------------------------------------------------------------

def _save(fig, path):
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)


def _segments(mask):
    """[start, end) index ranges where mask is constant, with its value."""
    edges = np.flatnonzero(np.diff(mask.astype(int))) + 1
    bounds = np.concatenate([[0], edges, [len(mask)]])
    return [(a, b, bool(mask[a])) for a, b in zip(bounds[:-1], bounds[1:])]


def plot_frequency_response(out):
    branch = read_columns(out / "frc_gsld_alpha5_branch.csv")
    sweeps = read_columns(out / "frc_gsld_alpha5_sweeps.csv")
    fig, ax = plt.subplots(figsize=(8, 4.8))
    f, x = branch["value"], branch["x_max_m"] * UM
    stable = branch["stable"] > 0.5
    for a, b, is_stable in _segments(stable):
        b = min(b + 1, len(f))  # join the segments
        ax.plot(f[a:b], x[a:b], "-" if is_stable else "--", color="k", lw=1.4,
                label=None)
    ax.plot([], [], "-", color="k", label="continuation, stable")
    ax.plot([], [], "--", color="k", label="continuation, unstable")
    for direction, marker, colour in (("forward", "^", "tab:orange"), ("backward", "v", "tab:blue")):
        rows = sweeps["direction"] == direction
        ax.plot(sweeps["value"][rows], sweeps["x_max_m"][rows] * UM, marker, ms=4, color=colour,
                mfc="none", label=f"sweep {'up' if direction == 'forward' else 'down'}")
    for event, marker, colour in (("fold", "o", "tab:red"), ("grazing", "s", "tab:green")):
        rows = branch["event"] == event
        ax.plot(f[rows], x[rows], marker, color=colour, ms=7, label=event)
    ax.set_xlabel("forcing frequency (Hz)")
    ax.set_ylabel("x max (um)")
    ax.set_title("GSLD, alpha = 5: frequency response")
    ax.legend(fontsize=8)
    _save(fig, out / "frc_gsld_alpha5.png")


def plot_diagram(out, stem, xlabel, title):
    strobe = read_columns(out / f"{stem}_strobe.csv")
    exponent = read_columns(out / f"{stem}_exponent.csv")
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.4), sharex=True,
                                      gridspec_kw={"height_ratios": [2.2, 1]})
    for verdict, colour in VERDICT_COLOURS.items():
        rows = strobe["verdict"] == verdict
        if rows.any():
            top.plot(strobe["value"][rows], strobe["strobe_x_m"][rows] * UM, ".", ms=1.2,
                     color=colour, linestyle="none")
            top.plot([], [], "s", color=colour, label=verdict)
    top.set_ylabel("strobe x(nT) (um)")
    top.set_title(title)
    top.legend(fontsize=8, markerscale=1.2)
    bottom.plot(exponent["value"], exponent["lyapunov_max"], "-", color="k", lw=1)
    bottom.axhline(0.0, color="0.5", lw=0.8)
    bottom.set_ylabel("lambda_1 (1/s)")
    bottom.set_xlabel(xlabel)
    _save(fig, out / f"{stem}.png")


def plot_basin(out):
    table = read_columns(out / "basin_gsld_alpha5_5400hz.csv")
    marks = read_columns(out / "basin_gsld_alpha5_5400hz_marks.csv")
    x0 = np.unique(table["x0_m"])
    v0 = np.unique(table["v0_m_s"])
    labels = table["attractor"].reshape(len(v0), len(x0))
    colours = ["0.35", "#f4cccc", "#cfe2f3", "#d9ead3", "#fff2cc"]  # not converged, 0, 1, ...
    fig, ax = plt.subplots(figsize=(6.4, 5.2))
    ax.imshow(labels + 1, origin="lower", aspect="auto", interpolation="nearest",
              cmap=matplotlib.colors.ListedColormap(colours), vmin=0, vmax=len(colours) - 1,
              extent=[x0[0] * UM, x0[-1] * UM, v0[0], v0[-1]])
    for attractor_id in sorted(set(int(a) for a in table["attractor"])):
        name = "not converged" if attractor_id < 0 else f"basin of orbit {attractor_id + 1}"
        ax.add_patch(matplotlib.patches.Rectangle((0, 0), 0, 0, color=colours[attractor_id + 1],
                                                  label=name))
    attractor = marks["kind"] == "attractor"
    ax.plot(marks["x_m"][attractor] * UM, marks["v_m_s"][attractor], "*", ms=14, color="k",
            label="stable orbits 1, 2 (strobe point)")
    for number, (x, v) in enumerate(zip(marks["x_m"][attractor], marks["v_m_s"][attractor])):
        ax.annotate(str(number + 1), (x * UM, v), textcoords="offset points", xytext=(8, -12))
    ax.plot(marks["x_m"][~attractor] * UM, marks["v_m_s"][~attractor], "x", ms=10, mew=2,
            color="tab:red", label="saddle (shooting)")
    ax.set_xlabel("x(0) (um)")
    ax.set_ylabel("x'(0) (m/s)")
    ax.set_title(f"Basins, GSLD alpha = 5 at {BASIN_FREQUENCY_HZ:g} Hz")
    ax.legend(fontsize=8, loc="upper right")
    _save(fig, out / "basin_gsld_alpha5_5400hz.png")


def plot(out):
    plot_frequency_response(out)
    plot_diagram(out, "diagram_frequency_defaults", "forcing frequency (Hz)",
                 "GSND, alpha = 0.5 (defaults): bifurcation diagram over frequency")
    plot_diagram(out, "diagram_alpha_1khz", "load ratio alpha",
                 "GSND at 1 kHz: bifurcation diagram over the load ratio")
    plot_basin(out)


def main(argv=None):
    return run_figure_script(argv, "python3 -m gearrattle.dynamics_figures", __doc__,
                             "out/dynamics",
                             lambda client, out: compute(client, out,
                                                         lambda text: print(text, file=sys.stderr)),
                             plot)


if __name__ == "__main__":
    sys.exit(main())
