"""python3 -m gearrattle.system_figures --address HOST:PORT [--out DIR]

Against a running gearrattle-server: the frequency response of NLvib's two-DOF oscillator
with a unilateral spring (examples/systems/nlvib_two_dof.json) through the service, as
sequential steady states swept up and down in W, each started from the previous one's
strobe state; the fundamental amplitude |Q_1| of both coordinates, whether the orbit hits
the stop and whether it is stable. Writes the CSV and draws the PNG from it; --plot-only
redraws without a server.
"""

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only
import matplotlib.pyplot as plt  # noqa: E402

from gearrattle.figure_script import run_figure_script  # noqa: E402
from gearrattle.reproduce.csv_tables import read_columns, write_columns  # noqa: E402
from gearrattle.system import System  # noqa: E402

DPI = 90
W_FROM, W_TO, W_STEPS = 0.5, 0.8, 121  # rad/s, NLvib's range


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


def compute(client, out):
    system = System.from_file(example("nlvib_two_dof.json"))
    table = {}
    for direction in ("up", "down"):
        rows = sweep(client, system, direction)
        for key, column in rows.items():
            table.setdefault(key, []).extend(column)
    write_columns(out / "nlvib_two_dof_response.csv", table)
    peak = max(range(len(table["w_rad_s"])), key=lambda i: table["q2_fundamental"][i])
    return {"peak_q2_fundamental": table["q2_fundamental"][peak],
            "peak_w_rad_s": table["w_rad_s"][peak],
            "not_converged": int(len(table["converged"]) - sum(table["converged"])),
            "unstable_converged": int(sum(c and not s for c, s in
                                          zip(table["converged"], table["stable"])))}


def plot(out):
    t = read_columns(out / "nlvib_two_dof_response.csv")
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for direction, marker, colour in (("up", "o", "tab:blue"), ("down", "x", "tab:orange")):
        pick = (t["direction"] == direction) & (t["converged"] == 1)
        ax.plot(t["w_rad_s"][pick], t["q2_fundamental"][pick], marker, ms=3.5, color=colour,
                mfc="none", label=f"swept {direction}")
        unstable = pick & (t["stable"] == 0)
        ax.plot(t["w_rad_s"][unstable], t["q2_fundamental"][unstable], "s", ms=6, mfc="none",
                color="tab:red", label=None if direction == "down" else "unstable")
    missed = t["converged"] == 0
    if missed.any():
        ax.plot(t["w_rad_s"][missed], 0 * t["w_rad_s"][missed], "|", color="0.4",
                label="did not settle (not periodic)")
    ax.set_xlabel("W (rad/s)")
    ax.set_ylabel("|Q_1| of q2, fundamental amplitude")
    ax.set_title("NLvib's two-DOF oscillator with a unilateral spring: exact steady states")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "nlvib_two_dof_response.png", dpi=DPI)
    plt.close(fig)


def main(argv=None):
    return run_figure_script(argv, "python3 -m gearrattle.system_figures", __doc__,
                             "out/systems", compute, plot)


if __name__ == "__main__":
    sys.exit(main())
