"""python3 -m gearrattle.rattle_figures --address HOST:PORT [--out DIR] [--gearbox FILE]

Against a running gearrattle-server: the figures of docs/rattle.md, computed through the
service and written with their CSV tables under DIR/:

- loose_gear_three_harmonics: the time history of a loose gear whose pinion shaft
  fluctuates at three engine orders (acceleration on top, x / b below);
- rattle_map: a 2-D sweep over shaft speed and excitation scale, coloured by the rattle
  index, with the rigid-tooth onset J_g (R_p / R_g) A = T_drag drawn over it;
- gearbox_bars: the per-gear impact power and rattle index of a gearbox file (default
  examples/gearbox/idle_5speed.json).

summary.json holds the numbers docs/rattle.md quotes (and the e2e test checks).
"""

import argparse
import json
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gearrattle.client import Client  # noqa: E402
from gearrattle.reproduce.csv_tables import write_columns  # noqa: E402

DPI = 90
# A loose gear on the default pair's gear side, driven by a 4-cylinder engine's idle:
# firing order 2 of the shaft speed, three engine orders with falling amplitudes.
LOOSE_GEAR = {
    "shaft_speed_rpm": 800.0, "firing_order": 2.0, "drag_torque": 0.05,
    "viscous_drag": 1e-4, "damping_ratio": 0.1,
    "acceleration_harmonic": ["1:600:0", "2:200:0.8", "3:80:2.0"],
}
MAP_SPEEDS = np.linspace(600.0, 3000.0, 25)   # rpm
MAP_SCALES = np.linspace(0.05, 2.0, 27)        # times LOOSE_GEAR's harmonics


def acceleration(t, omega, harmonics, scale=1.0):
    """The pinion's angular acceleration sum_j A_j sin(j w t + phi_j), rad/s^2."""
    total = np.zeros_like(t)
    for text in harmonics:
        order, amplitude, phase = (float(p) for p in text.split(":"))
        total += scale * amplitude * np.sin(order * omega * t + phase)
    return total


def time_history(client, out):
    steady = client.steady(**LOOSE_GEAR)
    period = steady["resolved"]["period_s"]
    run = client.simulate(t_end=40 * period, sample_dt=period / 400, **LOOSE_GEAR)
    last = run["t_s"] >= 36 * period  # four periods once the start has died away
    t = run["t_s"][last]
    b = steady["resolved"]["half_backlash_m"]
    omega = steady["resolved"]["omega_rad_s"]
    columns = {"t_s": t, "x_over_b": run["x_m"][last] / b,
               "acceleration_rad_s2": acceleration(t, omega, LOOSE_GEAR["acceleration_harmonic"])}
    write_columns(out / "loose_gear_three_harmonics.csv", columns)
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 5), sharex=True)
    top.plot(t * 1e3, columns["acceleration_rad_s2"], color="tab:purple")
    top.set_ylabel("pinion accel. (rad/s$^2$)")
    top.set_title("Loose gear at 800 rpm idle, engine orders 2, 4, 6")
    bottom.plot(t * 1e3, columns["x_over_b"], color="tab:blue")
    for level in (1.0, -1.0):
        bottom.axhline(level, color="0.4", lw=0.8, ls="--")
    bottom.set_ylabel("x / b")
    bottom.set_xlabel("t (ms)")
    bottom.text(0.01, 0.04, "x = b: driving flank,  x = -b: back flank", transform=bottom.transAxes,
                fontsize=8, color="0.3")
    fig.tight_layout()
    fig.savefig(out / "loose_gear_three_harmonics.png", dpi=DPI)
    plt.close(fig)
    return {"status": steady["status"], "outcome": steady["outcome"],
            "multiplicity": steady["multiplicity"], "rattle_index": steady["rattle_index"],
            "impact_rate_hz": steady["impact_rate_driving_hz"] + steady["impact_rate_driven_hz"],
            "input_power_w": steady["input_power_w"],
            "dissipated_power_w": steady["dissipated_power_w"]}


def onset_scale(resolved_model, gear_inertia, speeds_rpm):
    """The rigid-tooth onset: the excitation scale at which the inertia torque the pinion's
    deceleration asks of the gear, J_g (R_p / R_g) max(-a(t)), equals the drag torque
    T_drag + c_d W_g (the mean drag at that speed)."""
    rp, rg = resolved_model["pinion_base_radius_m"], resolved_model["gear_base_radius_m"]
    t = np.linspace(0.0, 2.0 * math.pi, 20001)
    peak = np.max(-acceleration(t, 1.0, LOOSE_GEAR["acceleration_harmonic"]))
    gear_speed = np.asarray(speeds_rpm) * 2.0 * math.pi / 60.0 * rp / rg
    drag = LOOSE_GEAR["drag_torque"] + LOOSE_GEAR["viscous_drag"] * gear_speed
    return drag / (gear_inertia * rp / rg * peak)


def rattle_map(client, out):
    points = client.sweep_arrays("shaft_speed_rpm", values=MAP_SPEEDS,
                                 outer_param="excitation_scale", outer_values=MAP_SCALES,
                                 **LOOSE_GEAR)
    shape = (len(MAP_SCALES), len(MAP_SPEEDS))
    index = points["rattle_index"].reshape(shape)
    write_columns(out / "rattle_map.csv", {
        "shaft_speed_rpm": points["shaft_speed_rpm"], "excitation_scale": points["excitation_scale"],
        "rattle_index": points["rattle_index"],
        "rattle_index_uncertainty": points["rattle_index_uncertainty"],
        "metrics_basis": points["metrics_basis"], "status": points["status"],
        "outcome": points["outcome"]})
    probe = client.steady(**LOOSE_GEAR)
    gear_inertia = client.describe()["defaults"]["gear_inertia"]
    onset = onset_scale(probe["resolved"], gear_inertia, MAP_SPEEDS)
    # Where the service's first separating scale sits against the rigid-tooth onset.
    impacting = points["status"].reshape(shape) != "non_impact"
    first = [MAP_SCALES[np.argmax(impacting[:, j])] if impacting[:, j].any() else math.nan
             for j in range(len(MAP_SPEEDS))]
    fig, (ax, spread) = plt.subplots(1, 2, figsize=(13, 5))
    mesh = ax.pcolormesh(MAP_SPEEDS, MAP_SCALES, index, shading="nearest", cmap="magma")
    fig.colorbar(mesh, ax=ax, label="rattle index (dB re 1 pW)")
    # Where the motion never settles the index is an average: its standard error.
    averaged = (points["metrics_basis"] == "averaged").reshape(shape)
    error = np.where(averaged, points["rattle_index_uncertainty"].reshape(shape), np.nan)
    shown = spread.pcolormesh(MAP_SPEEDS, MAP_SCALES, error, shading="nearest", cmap="viridis")
    fig.colorbar(shown, ax=spread, label="standard error of the averaged index (dB)")
    spread.set_xlabel("pinion shaft speed (rpm)")
    spread.set_ylabel("excitation scale (x the three harmonics)")
    spread.set_title(f"{int(averaged.sum())} points averaged (motion never settles); "
                     "blank: periodic, exact")
    ax.plot(MAP_SPEEDS, onset, color="cyan", lw=2,
            label=r"rigid-tooth onset $J_g (R_p/R_g)\,\max(-a) = T_{drag} + c_d \Omega_g$")
    ax.set_xlabel("pinion shaft speed (rpm)")
    ax.set_ylabel("excitation scale (x the three harmonics)")
    ax.set_ylim(MAP_SCALES[0], MAP_SCALES[-1])
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title("Rattle map of a loose gear (GSND, zeta 0.1)")
    fig.tight_layout()
    fig.savefig(out / "rattle_map.png", dpi=DPI)
    plt.close(fig)
    return {"points": int(len(points["index"])),
            "not_converged": int(np.sum(points["outcome"] != "converged")),
            "averaged": int(np.sum(points["metrics_basis"] == "averaged")),
            "largest_index_uncertainty_db": float(np.nanmax(error)) if averaged.any() else 0.0,
            "onset_scale_at_600_rpm": float(onset[0]), "onset_scale_at_3000_rpm": float(onset[-1]),
            "first_impacting_scale": [float(s) for s in first],
            "onset_scale": [float(s) for s in onset]}


def gearbox_bars(client, out, gearbox_file):
    lines = list(client.gearbox_file(gearbox_file))
    gears = sorted((line for line in lines if not line.get("total")), key=lambda g: g["index"])
    total = next(line for line in lines if line.get("total"))
    names = [g["name"] for g in gears]
    write_columns(out / "gearbox.csv", {
        "name": names, "outcome": [g["outcome"] for g in gears],
        "status": [g["status"] for g in gears],
        "impact_rate_hz": [g["impact_rate_driving_hz"] + g["impact_rate_driven_hz"] for g in gears],
        "impact_energy_rate_w": [g["impact_energy_rate_w"] for g in gears],
        "input_power_w": [g["input_power_w"] for g in gears],
        "rattle_index": [g["rattle_index"] for g in gears]})
    fig, (left, right) = plt.subplots(1, 2, figsize=(9, 4))
    x = np.arange(len(names))
    colours = ["tab:blue" if g["outcome"] == "converged" else "tab:orange" for g in gears]
    # Error bars: two standard errors of the averaged gears (zero for periodic ones).
    left.bar(x, [g["impact_energy_rate_w"] * 1e3 for g in gears], color=colours,
             yerr=[2e3 * g["impact_energy_rate_w_uncertainty"] for g in gears], capsize=4)
    left.set_ylabel("impact energy rate (mW)")
    right.bar(x, [g["rattle_index"] for g in gears], color=colours,
              yerr=[2 * g["rattle_index_uncertainty"] for g in gears], capsize=4)
    right.axhline(total["rattle_index"], color="tab:red", ls="--",
                  label=f"gearbox total {total['rattle_index']:.2f} +- "
                        f"{total['rattle_index_uncertainty']:.2g} dB")
    right.set_ylabel("rattle index (dB re 1 pW)")
    right.set_ylim(min(g["rattle_index"] for g in gears) - 5, total["rattle_index"] + 2)
    right.legend(fontsize=8, loc="lower right")
    for axis in (left, right):
        axis.set_xticks(x, names, rotation=20)
    fig.suptitle(f"{Path(gearbox_file).name}: blue periodic, orange never settles (averaged, "
                 "bars of two standard errors)")
    fig.tight_layout()
    fig.savefig(out / "gearbox_bars.png", dpi=DPI)
    plt.close(fig)
    return {"gears": [{key: g[key] for key in ("name", "outcome", "status", "impact_rate_driving_hz",
                                               "impact_rate_driven_hz", "impact_velocity_rms_m_s",
                                               "impact_energy_rate_w", "input_power_w",
                                               "dissipated_power_w", "rattle_index", "metrics_basis",
                                               "impact_energy_rate_w_uncertainty",
                                               "rattle_index_uncertainty")}
                      for g in gears],
            "total": total}


def spectra(client, out):
    """The loose gear's periodic orbit as an order spectrum, and the default pair at 1 kHz,
    alpha 0.3 (never settles) by Welch's estimate."""
    periodic = client.spectrum(max_order=24, **LOOSE_GEAR)
    chaotic = client.spectrum(frequency_hz=1000, load_ratio=0.3, max_order=16,
                              spectrum_periods=512, segment_periods=16)
    write_columns(out / "spectrum_periodic.csv", {key: periodic[key] for key in (
        "order", "frequency_hz", "acceleration_m_s2", "mesh_force_n")})
    write_columns(out / "spectrum_chaotic.csv", {key: chaotic[key] for key in (
        "order", "frequency_hz", "acceleration_m_s2", "mesh_force_n")})
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4))
    left.stem(periodic["order"][1:], periodic["acceleration_m_s2"][1:], basefmt=" ")
    left.set_yscale("log")
    left.set_xlabel("order of the firing frequency")
    left.set_ylabel("|a| (m/s^2)")
    left.set_title(f"loose gear, periodic: exact lines ({periodic['resolution_hz']:.3g} Hz apart)")
    right.semilogy(chaotic["order"][1:], chaotic["acceleration_m_s2"][1:], lw=1)
    right.set_xlabel("frequency / forcing frequency")
    right.set_ylabel("|a| (m/s^2)")
    right.set_title(f"1 kHz, alpha 0.3, never settles: Welch, {chaotic['window']},\n"
                    f"{chaotic['segments']} segments, resolution {chaotic['resolution_hz']:.4g} Hz")
    fig.tight_layout()
    fig.savefig(out / "spectra.png", dpi=DPI)
    plt.close(fig)
    return {"periodic": {"basis": periodic["basis"], "multiplicity": periodic["multiplicity"],
                         "resolution_hz": periodic["resolution_hz"]},
            "chaotic": {"basis": chaotic["basis"], "window": chaotic["window"],
                        "segments": chaotic["segments"], "resolution_hz": chaotic["resolution_hz"],
                        "peak_order": float(chaotic["order"][1 + int(np.argmax(chaotic["acceleration_m_s2"][1:]))])}}


def waterfall(client, out):
    """A run-up of the default pair (GSND, alpha 0.5) from 500 to 5000 Hz over 2 s: the
    acceleration's spectrum in windows of 40 ms against the order of the instantaneous
    forcing frequency."""
    f0, f1, duration, dt = 500.0, 5000.0, 2.0, 1.0 / 320000.0
    run = client.simulate(duration, sample_dt=dt, events=False, frequency_hz=f0, load_ratio=0.5,
                          ramp_to_frequency_hz=f1)
    t, a = run["t_s"], run["a_m_s2"]
    window = int(0.04 / dt)
    hann = 0.5 * (1 - np.cos(2 * np.pi * np.arange(window) / window))
    orders = np.linspace(0.0, 8.0, 161)
    columns, speeds = [], []
    for start in range(0, len(a) - window, window // 2):
        segment = a[start:start + window]
        amplitude = 2 * np.abs(np.fft.rfft((segment - segment.mean()) * hann)) / hann.sum()
        frequency = np.fft.rfftfreq(window, dt)
        f_now = f0 + (f1 - f0) * t[start + window // 2] / duration
        columns.append(np.interp(orders * f_now, frequency, amplitude))
        speeds.append(f_now)
    table = np.array(columns).T
    fig, ax = plt.subplots(figsize=(8, 5))
    mesh = ax.pcolormesh(speeds, orders, np.log10(table + 1e-3), shading="nearest", cmap="inferno")
    fig.colorbar(mesh, ax=ax, label="log10 |a| (m/s^2), Hann windows of 40 ms")
    ax.set_xlabel("forcing frequency (Hz), ramped 500 -> 5000 Hz over 2 s")
    ax.set_ylabel("order of the forcing frequency")
    ax.set_title("Run-up (GSND, alpha 0.5, CVODE): waterfall of the acceleration")
    fig.tight_layout()
    fig.savefig(out / "run_up_waterfall.png", dpi=DPI)
    plt.close(fig)
    return {"samples": int(len(t)), "windows": len(columns), "message": run["summary"]["message"]}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--address", required=True)
    parser.add_argument("--out", default="docs/figures/rattle")
    parser.add_argument("--gearbox", default="examples/gearbox/idle_5speed.json")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with Client(args.address, timeout_s=300) as client:
        summary = {"time_history": time_history(client, out), "rattle_map": rattle_map(client, out),
                   "gearbox": gearbox_bars(client, out, args.gearbox), "spectra": spectra(client, out),
                   "run_up": waterfall(client, out)}
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    print(json.dumps({"time_history": summary["time_history"],
                      "gearbox_total": summary["gearbox"]["total"]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
