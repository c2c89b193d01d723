"""python3 -m gearrattle.system_figures --address HOST:PORT [--out DIR]

Against a running gearrattle-server: the frequency response of NLvib's two-DOF oscillator
with a unilateral spring (examples/systems/nlvib_two_dof.json) through the service: its
branch of period-1 orbits by continuation (stable and unstable, with its events), and
sequential steady states swept up and down in W, each started from the previous one's
strobe state (what a time simulation settles on: the period-2 orbits past the doubling).
The fundamental amplitude |Q_1| of q2 against W, with NLvib's own harmonic balance and
shooting (run once under Octave; nlvib_octave_*.csv in the output directory, see
docs/systems.md) when they are there. Then the basins of attraction of NLvib's oscillator
at W = 0.754 rad/s, where a period-1 and a period-2 orbit coexist: a 2-D sweep over the
starts q1(0) and q1'(0), each point labelled by the orbit it settles on. Writes the CSVs
and draws the PNGs from them; --plot-only redraws without a server.
"""

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gearrattle.figure_script import run_figure_script  # noqa: E402
from gearrattle.reproduce.csv_tables import read_columns, write_columns  # noqa: E402
from gearrattle.system import System  # noqa: E402

DPI = 90
W_FROM, W_TO, W_STEPS = 0.5, 0.8, 121  # rad/s, NLvib's range
# The basins: W where the period-1 and period-2 orbits coexist, a square of starts.
BASIN_W = 0.754
BASIN_RANGE, BASIN_STEPS = 1.5, 41


def example(name):
    here = Path(__file__).resolve()
    for parent in here.parents:
        candidate = parent / "examples" / "systems" / name
        if candidate.exists():
            return candidate
    raise FileNotFoundError(f"examples/systems/{name} (run from a checkout)")


def sweep(client, system, direction):
    values = [W_FROM + (W_TO - W_FROM) * i / (W_STEPS - 1) for i in range(W_STEPS)]
    if direction == "down":
        values.reverse()
    rows = {"w_rad_s": [], "direction": [], "converged": [], "multiplicity": [], "stable": [],
            "q1_fundamental": [], "q2_fundamental": [], "q1_max": [], "entries": [],
            "largest_multiplier_modulus": []}
    state = None
    for w in values:
        current = system.with_frequency(w / (2 * math.pi))
        if state is not None:
            current.initial_state = {"q": state[:2], "v": state[2:]}
        r = client.steady(system=current, max_periods=20000)
        rows["w_rad_s"].append(w)
        rows["direction"].append(direction)
        rows["converged"].append(int(r["converged"]))
        rows["multiplicity"].append(r["multiplicity"])
        rows["stable"].append(int(r["stable"]))
        q1, q2 = r["coordinates"]
        rows["q1_fundamental"].append(q1["fourier_amplitudes"][1])
        rows["q2_fundamental"].append(q2["fourier_amplitudes"][1])
        rows["q1_max"].append(q1["max"])
        rows["entries"].append(r["clearances"][0]["entries_upper"])
        log_moduli = r["floquet_log_moduli"]
        rows["largest_multiplier_modulus"].append(math.exp(log_moduli[0]) if log_moduli else math.nan)
        if r["converged"]:
            state = r["strobe_state"]
    return rows


def branch(client, system, out):
    traced = client.continuation("frequency_hz", W_TO / (2 * math.pi), W_FROM / (2 * math.pi),
                                 system=system, max_points=2000)
    points = traced["points"]
    write_columns(out / "nlvib_two_dof_branch.csv", {
        "w_rad_s": [p["value"] * 2 * math.pi for p in points],
        "q2_fundamental": [p["coordinates"][1]["fourier_amplitudes"][1] for p in points],
        "stable": [int(p["stable"]) for p in points],
        "event": [p["event"] or "" for p in points]})
    events = [{"event": p["event"], "w_rad_s": p["value"] * 2 * math.pi,
               "q2_fundamental": p["coordinates"][1]["fourier_amplitudes"][1]}
              for p in points if p["event"]]
    peak = max(points, key=lambda p: p["coordinates"][1]["fourier_amplitudes"][1])
    return {"points": len(points), "end": traced["summary"]["end"], "events": events,
            "period1_peak_q2_fundamental": peak["coordinates"][1]["fourier_amplitudes"][1],
            "period1_peak_w_rad_s": peak["value"] * 2 * math.pi}


IDLER_FROM_HZ, IDLER_TO_HZ, IDLER_STEPS = 1200.0, 3500.0, 93


def idler_train(client, out):
    """The two-mesh idler train (examples/systems/idler_train.json): its branch from 3.5 kHz
    down to 1.2 kHz, and steady states swept both ways (each from its neighbour's)."""
    system = System.from_file(example("idler_train.json"))
    traced = client.continuation("frequency_hz", IDLER_TO_HZ, IDLER_FROM_HZ, system=system,
                                 max_points=2000)
    points = traced["points"]
    write_columns(out / "idler_train_branch.csv", {
        "frequency_hz": [p["value"] for p in points],
        "output_fundamental_m": [p["coordinates"][1]["fourier_amplitudes"][1] for p in points],
        "stable": [int(p["stable"]) for p in points],
        "event": [p["event"] or "" for p in points]})
    rows = {"frequency_hz": [], "direction": [], "converged": [], "multiplicity": [],
            "output_fundamental_m": []}
    for direction in ("up", "down"):
        values = [IDLER_FROM_HZ + (IDLER_TO_HZ - IDLER_FROM_HZ) * i / (IDLER_STEPS - 1)
                  for i in range(IDLER_STEPS)]
        if direction == "down":
            values.reverse()
        state = None
        for f in values:
            current = system.with_frequency(f)
            if state is not None:
                current.initial_state = {"q": state[:2], "v": state[2:]}
            r = client.steady(system=current, max_periods=20000)
            rows["frequency_hz"].append(f)
            rows["direction"].append(direction)
            rows["converged"].append(int(r["converged"]))
            rows["multiplicity"].append(r["multiplicity"])
            rows["output_fundamental_m"].append(r["coordinates"][1]["fourier_amplitudes"][1])
            if r["converged"]:
                state = r["strobe_state"]
    write_columns(out / "idler_train_sweeps.csv", rows)
    return {"points": len(points), "end": traced["summary"]["end"],
            "events": [{"event": p["event"], "frequency_hz": p["value"]} for p in points
                       if p["event"]],
            "sweep_not_converged": int(len(rows["converged"]) - sum(rows["converged"]))}


def plot_idler_train(out):
    b = read_columns(out / "idler_train_branch.csv")
    fig, ax = plt.subplots(figsize=(7.5, 4.4))
    stable = b["stable"] == 1
    f, a = b["frequency_hz"], b["output_fundamental_m"] * 1e6
    ax.plot(f, np.where(stable, a, np.nan), "-", color="tab:blue", lw=1.6, label="branch, stable")
    ax.plot(f, np.where(stable, np.nan, a), "--", color="tab:red", lw=1.4, label="branch, unstable")
    marks = {"fold": ("o", "k"), "period_doubling": ("s", "tab:purple"),
             "neimark_sacker": ("D", "tab:green"), "grazing": ("v", "tab:orange")}
    for event, (marker, colour) in marks.items():
        pick = b["event"] == event
        ax.plot(f[pick], a[pick], marker, color=colour, mfc="none", ms=7, label=event.replace("_", " "))
    t = read_columns(out / "idler_train_sweeps.csv")
    for direction, marker in (("up", "."), ("down", "x")):
        pick = (t["direction"] == direction) & (t["converged"] == 1)
        ax.plot(t["frequency_hz"][pick], t["output_fundamental_m"][pick] * 1e6, marker,
                color="0.4", ms=4, label=f"steady states swept {direction}")
    ax.set_xlabel("forcing frequency (Hz)")
    ax.set_ylabel("|Q_1| of the output coordinate (um)")
    ax.set_title("Two-mesh idler train: exact branch and swept steady states")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out / "idler_train_response.png", dpi=DPI)
    plt.close(fig)


def basin(client, system, out):
    """Each start (q1(0), q1'(0)) of a grid, q2 starting at rest, labelled by the orbit it
    settles on: its multiplicity and its strobe cycle's smallest q1 (to 1e-9)."""
    at = system.with_frequency(BASIN_W / (2 * math.pi))
    points = list(client.sweep("initial_state.q[q1]", from_=-BASIN_RANGE, to=BASIN_RANGE,
                               steps=BASIN_STEPS, outer_param="initial_state.v[q1]",
                               outer_from=-BASIN_RANGE, outer_to=BASIN_RANGE,
                               outer_steps=BASIN_STEPS, system=at, max_periods=20000))
    rows = sorted(points, key=lambda p: p["index"])
    attractors, labels = {}, []
    for p in rows:
        if not p["valid"] or not p["converged"]:
            labels.append(-1)
            continue
        key = (p["multiplicity"], round(min(s[0] for s in p["strobe_cycle"]) / 1e-9))
        if key not in attractors:
            attractors[key] = (len(attractors), p)
        labels.append(attractors[key][0])
    write_columns(out / "nlvib_basin.csv",
                  {"q1_0": [p["value"] for p in rows], "v1_0": [p["outer_value"] for p in rows],
                   "attractor": labels})
    marks = {"attractor": [], "multiplicity": [], "q1": [], "v1": []}
    for index, p in attractors.values():
        for state in p["strobe_cycle"]:
            marks["attractor"].append(index)
            marks["multiplicity"].append(p["multiplicity"])
            marks["q1"].append(state[0])
            marks["v1"].append(state[2])
    write_columns(out / "nlvib_basin_marks.csv", marks)
    return {"attractors": len(attractors), "points": len(rows),
            "not_converged": labels.count(-1),
            "share_by_attractor": {str(i): labels.count(i) / len(rows) for i in range(len(attractors))},
            "multiplicities": [p["multiplicity"] for _, p in attractors.values()]}


def plot_basin(out):
    t = read_columns(out / "nlvib_basin.csv")
    marks = read_columns(out / "nlvib_basin_marks.csv")
    n = int(round(math.sqrt(len(t["attractor"]))))
    grid = np.asarray(t["attractor"], dtype=float).reshape(n, n)  # rows: v1(0), columns: q1(0)
    fig, ax = plt.subplots(figsize=(5.6, 5.0))
    colours = matplotlib.colors.ListedColormap(["0.85", "tab:blue", "tab:orange", "tab:green"])
    ax.imshow(grid + 1, origin="lower", cmap=colours, vmin=0, vmax=3, interpolation="nearest",
              extent=(-BASIN_RANGE, BASIN_RANGE, -BASIN_RANGE, BASIN_RANGE), aspect="auto")
    for index in sorted(set(int(a) for a in marks["attractor"])):
        pick = marks["attractor"] == index
        k = int(marks["multiplicity"][pick][0])
        ax.plot(marks["q1"][pick], marks["v1"][pick], "*", color="k", mfc=colours(index + 1),
                ms=12, label=f"period-{k} orbit's strobe points")
    ax.set_xlabel("q1(0)")
    ax.set_ylabel("q1'(0)")
    ax.set_title(f"NLvib's oscillator at W = {BASIN_W} rad/s: basins of attraction")
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "nlvib_basin.png", dpi=DPI)
    plt.close(fig)


def compute(client, out):
    system = System.from_file(example("nlvib_two_dof.json"))
    summary = {"branch": branch(client, system, out), "idler_train": idler_train(client, out),
               "basin": basin(client, system, out)}
    table = {}
    for direction in ("up", "down"):
        rows = sweep(client, system, direction)
        for key, column in rows.items():
            table.setdefault(key, []).extend(column)
    write_columns(out / "nlvib_two_dof_response.csv", table)
    peak = max(range(len(table["w_rad_s"])), key=lambda i: table["q2_fundamental"][i])
    summary["sweeps"] = {"peak_q2_fundamental": table["q2_fundamental"][peak],
                         "peak_w_rad_s": table["w_rad_s"][peak],
                         "peak_multiplicity": table["multiplicity"][peak],
                         "not_converged": int(len(table["converged"]) - sum(table["converged"]))}
    return summary


def plot(out):
    fig, ax = plt.subplots(figsize=(7.5, 4.6))
    b = read_columns(out / "nlvib_two_dof_branch.csv")
    stable = b["stable"] == 1
    w, a = b["w_rad_s"], b["q2_fundamental"]
    ax.plot(w, np.where(stable, a, np.nan), "-", color="tab:blue", lw=1.6,
            label="exact branch, stable (continuation)")
    ax.plot(w, np.where(stable, np.nan, a), "--", color="tab:red", lw=1.4, label="exact branch, unstable")
    marks = {"fold": ("o", "k"), "period_doubling": ("s", "tab:purple"),
             "neimark_sacker": ("D", "tab:green"), "grazing": ("v", "tab:orange")}
    for event, (marker, colour) in marks.items():
        pick = b["event"] == event
        ax.plot(w[pick], a[pick], marker, color=colour, mfc="none", ms=7, label=event.replace("_", " "))
    t = read_columns(out / "nlvib_two_dof_response.csv")
    k2 = (t["converged"] == 1) & (t["multiplicity"] > 1)
    ax.plot(t["w_rad_s"][k2], t["q2_fundamental"][k2], ".", color="0.35", ms=4,
            label="swept steady states with k > 1")
    for name, style, label in (("nlvib_octave_hb.csv", (0, (1, 1)), "NLvib HB, H = 21 (Octave)"),
                               ("nlvib_octave_shooting.csv", (0, (4, 2)), "NLvib shooting, Newmark")):
        if (out / name).exists():
            n = read_columns(out / name)
            ax.plot(n["W_rad_s"], n["q2_fundamental_amplitude"], linestyle=style, color="0.5",
                    lw=1.0, label=label)
    ax.set_xlim(W_FROM, W_TO)
    ax.set_xlabel("W (rad/s)")
    ax.set_ylabel("|Q_1| of q2 (fundamental amplitude)")
    ax.set_title("NLvib's two-DOF oscillator with a unilateral spring")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    fig.tight_layout()
    fig.savefig(out / "nlvib_two_dof_response.png", dpi=DPI)
    plt.close(fig)
    if (out / "idler_train_branch.csv").exists():
        plot_idler_train(out)
    if (out / "nlvib_basin.csv").exists():
        plot_basin(out)


def main(argv=None):
    return run_figure_script(argv, "python3 -m gearrattle.system_figures", __doc__,
                             "out/systems", compute, plot)


if __name__ == "__main__":
    sys.exit(main())
