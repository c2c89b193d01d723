"""python3 -m gearrattle.driveline_figures --address HOST:PORT [--out DIR]

Against a running gearrattle-server, the figures of docs/drivelines.md, each through the
service's driveline sweep: the neutral-rattle driveline (examples/drivelines/
neutral_rattle.json) swept in engine speed for two pre-damper stiffnesses of its clutch
damper (the first stage of both sides), its rattle index per contact and in total; its
order spectrum at idle (800 rpm), every body's speed amplitude per engine order; and the
idler train (examples/drivelines/idler_train.json) excited at its input's tooth-mesh
order (24) instead of the engine's, under a 2 N m load: its response swept up in speed
under continuation through the meshes' resonance, with each point's stability (a stable
orbit of period k, an unstable one, or motion that does not repeat, averaged). Writes the
CSVs and draws the PNGs from them; --plot-only redraws without a server.
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gearrattle.driveline import Driveline  # noqa: E402
from gearrattle.figure_script import run_figure_script  # noqa: E402
from gearrattle.reproduce.csv_tables import read_columns, write_columns  # noqa: E402

DPI = 90
PREDAMPERS = (10.0, 40.0)  # N m/rad, the clutch damper's first stage on both sides
NEUTRAL_RPM = (600.0, 1400.0, 17)
IDLE_RPM = 800.0
IDLER_RPM = (2000.0, 10000.0, 41)
# The idler train at its mesh order: 24 teeth on the input, 2000 rad/s^2 at that order
# (a transmission error of ~0.1 um at 1500 rpm), a 2 N m load.
IDLER_MESH_ORDER, IDLER_ACCELERATION, IDLER_LOAD = 24.0, 2000.0, 2.0


def example(name):
    here = Path(__file__).resolve()
    for parent in here.parents:
        candidate = parent / "examples" / "drivelines" / name
        if candidate.exists():
            return candidate
    raise FileNotFoundError(f"examples/drivelines/{name} (run from a checkout)")


def with_predamper(line, stiffness):
    line = line.with_stage("clutch damper", "drive", 0, stiffness_nm_per_rad=stiffness)
    return line.with_stage("clutch damper", "coast", 0, stiffness_nm_per_rad=stiffness)


def basis(point):
    if point["converged"]:
        return "periodic" if point["stable"] else "unstable"
    return "averaged"


def neutral_sweeps(client, out):
    line = Driveline.from_file(example("neutral_rattle.json"))
    start, stop, steps = NEUTRAL_RPM
    rows = {"predamper_nm_per_rad": [], "speed_rpm": [], "basis": [], "rattle_index_db": [],
            "impact_energy_rate_w": []}
    contact_names = None
    for stiffness in PREDAMPERS:
        points = client.driveline_sweep(with_predamper(line, stiffness), "speed_rpm", from_=start,
                                        to=stop, steps=steps, timeout_s=1800)
        for p in points:
            d = p["driveline"]
            if contact_names is None:
                contact_names = [c["name"] for c in d["contacts"]]
                for name in contact_names:
                    rows[f"{name} rattle_index_db"] = []
            rows["predamper_nm_per_rad"].append(stiffness)
            rows["speed_rpm"].append(p["value"])
            rows["basis"].append(basis(p))
            rows["rattle_index_db"].append(d["rattle_index"])
            rows["impact_energy_rate_w"].append(d["impact_energy_rate_w"])
            for c in d["contacts"]:
                rows[f"{c['name']} rattle_index_db"].append(c["rattle_index"])
    write_columns(out / "neutral_rattle_index.csv", rows)
    return rows


def idle_spectrum(client, out):
    line = Driveline.from_file(example("neutral_rattle.json")).with_excitation(speed_rpm=IDLE_RPM)
    d = client.driveline(line)
    rows = {"body": [], "engine_order": [], "speed_amplitude_rad_s": [], "angle_amplitude_rad": []}
    for b in d["driveline"]["bodies"]:
        for line_ in b["orders"]:
            rows["body"].append(b["name"])
            rows["engine_order"].append(line_["engine_order"])
            rows["speed_amplitude_rad_s"].append(line_["speed_rad_s"])
            rows["angle_amplitude_rad"].append(line_["angle_rad"])
    write_columns(out / "neutral_idle_orders.csv", rows)
    return d


def idler_response(client, out):
    d = Driveline.from_file(example("idler_train.json")).to_dict()
    d["bodies"][2]["load_torque_nm"] = IDLER_LOAD
    d["excitation"].update(firing_order=IDLER_MESH_ORDER, acceleration_harmonics=[
        {"order": 1, "amplitude": IDLER_ACCELERATION, "phase_rad": 0.0}])
    line = Driveline.from_dict(d)
    start, stop, steps = IDLER_RPM
    points = client.driveline_sweep(line, "speed_rpm", from_=start, to=stop, steps=steps,
                                    continuation="forward", timeout_s=1800)
    rows = {"speed_rpm": [], "mesh_frequency_hz": [], "basis": [], "multiplicity": [],
            "rattle_index_db": [], "output_order1_speed_rad_s": [], "idler_order1_speed_rad_s": [],
            "idler_relative_speed_rms_rad_s": []}
    for p in points:
        d = p["driveline"]
        bodies = {b["name"]: b for b in d["bodies"]}
        rows["speed_rpm"].append(p["value"])
        rows["mesh_frequency_hz"].append(p["value"] * IDLER_MESH_ORDER / 60.0)
        rows["basis"].append(basis(p))
        rows["multiplicity"].append(p["multiplicity"])
        rows["rattle_index_db"].append(d["rattle_index"])
        rows["output_order1_speed_rad_s"].append(bodies["output"]["orders"][0]["speed_rad_s"])
        rows["idler_order1_speed_rad_s"].append(bodies["idler"]["orders"][0]["speed_rad_s"])
        rows["idler_relative_speed_rms_rad_s"].append(bodies["idler"]["relative_speed_rms_rad_s"])
    write_columns(out / "idler_train_response.csv", rows)
    return rows


def compute(client, out):
    neutral = neutral_sweeps(client, out)
    idle = idle_spectrum(client, out)
    idler = idler_response(client, out)
    summary = {}
    for stiffness in PREDAMPERS:
        picked = [i for i, k in enumerate(neutral["predamper_nm_per_rad"]) if k == stiffness]
        summary[f"predamper_{stiffness:g}_rattle_index_db"] = {
            f"{neutral['speed_rpm'][i]:g}": round(neutral["rattle_index_db"][i], 2) for i in picked}
        summary[f"predamper_{stiffness:g}_bases"] = sorted({neutral["basis"][i] for i in picked})
    summary["idle"] = {"outcome": idle["outcome"], "averaged_periods": idle["averaged_periods"],
                       "rattle_index_db": round(idle["driveline"]["rattle_index"], 2)}
    summary["idler_train_bases"] = {b: idler["basis"].count(b) for b in sorted(set(idler["basis"]))}
    return summary


MARKERS = {"periodic": ("o", "stable periodic"), "unstable": ("x", "unstable periodic"),
           "averaged": ("s", "averaged (does not repeat)")}


def plot(out):
    n = read_columns(out / "neutral_rattle_index.csv")
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for stiffness, colour in zip(PREDAMPERS, ("tab:blue", "tab:red")):
        pick = n["predamper_nm_per_rad"] == stiffness
        ax.plot(n["speed_rpm"][pick], n["rattle_index_db"][pick], "-", color=colour,
                label=f"pre-damper {stiffness:g} N m/rad")
        for b, (marker, _) in MARKERS.items():
            sel = pick & (n["basis"] == b)
            ax.plot(n["speed_rpm"][sel], n["rattle_index_db"][sel], marker, color=colour,
                    fillstyle="none" if b != "periodic" else "full")
    for b, (marker, label) in MARKERS.items():
        ax.plot([], [], marker, color="grey", label=label)
    ax.set_xlabel("engine speed (rpm)")
    ax.set_ylabel("rattle index, all contacts (dB re 1 pW)")
    ax.set_title("Neutral rattle: the clutch pre-damper's stiffness")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "neutral_rattle_index.png", dpi=DPI)
    plt.close(fig)

    s = read_columns(out / "neutral_idle_orders.csv")
    bodies = list(dict.fromkeys(s["body"]))
    orders = sorted(set(s["engine_order"]))
    fig, ax = plt.subplots(figsize=(8, 4.5))
    width = 0.8 / len(bodies)
    for j, body in enumerate(bodies):
        pick = s["body"] == body
        ax.bar(np.array(s["engine_order"][pick]) + (j - len(bodies) / 2 + 0.5) * width,
               s["speed_amplitude_rad_s"][pick], width=width, label=body)
    ax.set_yscale("log")
    ax.set_xticks(orders)
    ax.set_xlabel("engine order")
    ax.set_ylabel("speed amplitude (rad/s)")
    ax.set_title(f"Neutral rattle at idle ({IDLE_RPM:g} rpm): order spectrum of each body")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(out / "neutral_idle_orders.png", dpi=DPI)
    plt.close(fig)

    r = read_columns(out / "idler_train_response.csv")
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    x = r["mesh_frequency_hz"]
    for b, (marker, label) in MARKERS.items():
        sel = r["basis"] == b
        top.plot(x[sel], r["output_order1_speed_rad_s"][sel], marker, label=label)
        bottom.plot(x[sel], r["rattle_index_db"][sel], marker, label=label)
    for i in np.flatnonzero((r["basis"] == "periodic") & (r["multiplicity"] > 1)):
        top.annotate(f"k={int(r['multiplicity'][i])}", (x[i], r["output_order1_speed_rad_s"][i]),
                     textcoords="offset points", xytext=(3, 5), fontsize=7)
    top.plot(x, r["output_order1_speed_rad_s"], "-", color="grey", lw=0.6)
    bottom.plot(x, r["rattle_index_db"], "-", color="grey", lw=0.6)
    top.set_ylabel("output speed at the mesh order (rad/s)")
    bottom.set_ylabel("rattle index (dB re 1 pW)")
    bottom.set_xlabel("mesh frequency (Hz): input speed x 24 / 60")
    top.set_title("Idler train excited at its mesh order, swept up (2 N m load)")
    top.legend(fontsize=8)
    top.grid(alpha=0.3)
    bottom.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out / "idler_train_response.png", dpi=DPI)
    plt.close(fig)


def main(argv=None):
    return run_figure_script(argv, "gearrattle.driveline_figures", __doc__, "docs/figures/drivelines",
                             compute, plot)


if __name__ == "__main__":
    sys.exit(main())
