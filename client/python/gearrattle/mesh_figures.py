"""python3 -m gearrattle.mesh_figures --address HOST:PORT [--out DIR]

Against a running gearrattle-server: the figures of docs/mesh-stiffness.md, computed
through the service and written with their CSV tables under DIR/:

- stiffness_under_history: the rectangular stiffness wave k(t) over one steady orbit,
  above the relative displacement x / b of that orbit;
- tongues: the largest Floquet multiplier |mu_1| of the non-impact orbit (found by
  shooting, stable or not) against f_m, the forcing at the mesh frequency, with the
  parametric instability regions (|mu_1| > 1) shaded and 2 f_n / j marked; below, the
  peak-to-peak x of the steady state the service settles on, with and without the wave;
- paper_thresholds: the paper's load-ratio sweep at 20 Hz and at 1 kHz forcing, with the
  constant k_m and with the wave (mesh at 25 forcing orders: a 25-tooth pinion whose
  shaft speed fluctuates once per revolution): the impact status against alpha.

summary.json holds the numbers docs/mesh-stiffness.md quotes.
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
# +-20 % about the paper's k_m over a contact ratio of 1.6 (k_mean 1.04e8 N/m): a
# realistic single-to-double pair ratio for a standard spur pair (K2 / K1 = 1.5).
WAVE = {"single_tooth_stiffness": 0.8e8, "double_tooth_stiffness": 1.2e8,
        "contact_ratio": 1.6}
ORDERS = 25  # mesh orders of the forcing in the threshold sweeps


def wave_stiffness(t, mesh_hz, phase=0.0, k1=0.8e8, k2=1.2e8, epsilon=1.6):
    """The rectangular wave, written out here from its definition (not read back)."""
    u = np.mod(phase / (2 * math.pi) + mesh_hz * t, 1.0)
    return np.where(u < epsilon - 1.0, k2, k1)


def stiffness_under_history(client, out):
    inputs = dict(WAVE, frequency_hz=2000.0, mesh_frequency_hz=4000.0, load_ratio=0.5,
                  samples_per_period=2000)
    steady = client.steady(include_orbit=True, **inputs)
    orbit = steady["orbit"]
    b = steady["resolved"]["half_backlash_m"]
    t0 = steady["periods_to_converge"] * steady["resolved"]["period_s"]
    t = orbit["t_s"]
    k = wave_stiffness(t0 + t, 4000.0)
    write_columns(out / "stiffness_under_history.csv",
                  {"t_s": t, "stiffness_n_per_m": k, "x_over_b": orbit["x_m"] / b})
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 4.5))
    top.step(t * 1e3, k / 1e8, where="post", color="tab:gray")
    top.set_ylabel("k(t) / 1e8 N/m")
    bottom.plot(t * 1e3, orbit["x_m"] / b, color="tab:blue")
    for level in (1.0, -1.0):
        bottom.axhline(level, color="black", lw=0.6, ls=":")
    bottom.set_ylabel("x / b")
    bottom.set_xlabel("t - n T (ms)")
    top.set_title("f = 2 kHz, f_m = 4 kHz, alpha 0.5, GSND: one steady orbit")
    fig.tight_layout()
    fig.savefig(out / "stiffness_under_history.png", dpi=DPI)
    plt.close(fig)
    return {"status": steady["status"], "multiplicity": steady["multiplicity"],
            "entries_driving": steady["entries_driving"],
            "entries_driven": steady["entries_driven"]}


def largest_multiplier(client, hz, guess):
    inputs = dict(WAVE, frequency_hz=hz, mesh_frequency_hz=hz, load_ratio=50.0,
                  samples_per_period=64)
    orbit = client.periodic_orbit(x0_m=guess, **inputs)
    moduli = orbit["floquet_log_moduli"]
    if not orbit["converged"] or orbit["status"] != "non_impact" or len(moduli) == 0:
        return float("nan"), orbit["status"]  # no non-impact orbit here (a gap in the curve)
    return math.exp(moduli[0]), orbit["status"]


def peak_to_peak(client, hz, with_wave):
    inputs = dict(frequency_hz=hz, load_ratio=5.0, samples_per_period=256)
    if with_wave:
        inputs.update(WAVE, mesh_frequency_hz=hz)
    steady = client.steady(**inputs)
    if steady["outcome"] != "converged":
        return float("nan"), steady["outcome"]
    b = steady["resolved"]["half_backlash_m"]
    return (steady["x_max_m"] - steady["x_min_m"]) / b, steady["status"]


def tongues(client, out):
    describe = client.steady(**dict(WAVE, frequency_hz=1000.0, mesh_frequency_hz=1000.0))
    resolved = describe["resolved"]
    fn = resolved["natural_frequency_rad_s"] / (2 * math.pi)
    # The static deflection as Newton's guess: the non-impact orbit is near it.
    guess = resolved["half_backlash_m"] + resolved["mean_force_n"] / resolved["stiffness_n_per_m"]
    freqs = np.linspace(0.3 * fn, 2.6 * fn, 139)
    mu, ptp_wave, ptp_const, statuses = [], [], [], []
    for hz in freqs:
        m, status = largest_multiplier(client, hz, guess)
        mu.append(m)
        statuses.append(status)
        ptp_wave.append(peak_to_peak(client, hz, True)[0])
        ptp_const.append(peak_to_peak(client, hz, False)[0])
    mu = np.asarray(mu)
    missing = [float(hz / fn) for hz, m in zip(freqs, mu) if not m == m]
    write_columns(out / "tongues.csv",
                  {"mesh_frequency_hz": freqs, "largest_multiplier": mu,
                   "x_peak_to_peak_over_b_wave": np.asarray(ptp_wave),
                   "x_peak_to_peak_over_b_constant": np.asarray(ptp_const)})
    unstable = mu > 1.0
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    top.semilogy(freqs / 1e3, mu, color="tab:red")
    top.axhline(1.0, color="black", lw=0.6)
    for j in (1, 2, 3):
        for axis in (top, bottom):
            axis.axvline(2 * fn / j / 1e3, color="tab:gray", lw=0.6, ls="--")
        top.text(2 * fn / j / 1e3, np.nanmax(mu) * 1.05, f"2 f_n / {j}", ha="center", fontsize=8)
    for axis in (top, bottom):
        axis.fill_between(freqs / 1e3, 0, 1, where=unstable, color="tab:red", alpha=0.15,
                          transform=axis.get_xaxis_transform(), step="mid")
    top.set_ylabel("|mu_1|, non-impact orbit")
    bottom.semilogy(freqs / 1e3, ptp_const, color="tab:gray", label="constant k_m")
    bottom.semilogy(freqs / 1e3, ptp_wave, color="tab:blue", label="K1 0.8e8, K2 1.2e8, eps 1.6")
    bottom.set_ylabel("steady peak-to-peak x / b")
    bottom.set_xlabel("f_m = f (kHz)")
    bottom.legend(fontsize=8)
    top.set_title("alpha 5 (shaded: parametrically unstable non-impact orbit)")
    fig.tight_layout()
    fig.savefig(out / "tongues.png", dpi=DPI)
    plt.close(fig)
    # The unstable bands as [low, high] in units of f_n.
    bands, start = [], None
    for hz, flag in zip(freqs, unstable):
        if flag and start is None:
            start = hz
        if not flag and start is not None:
            bands.append([start / fn, previous / fn])
            start = None
        previous = hz
    if start is not None:
        bands.append([start / fn, freqs[-1] / fn])
    return {"natural_frequency_hz": fn, "unstable_bands_over_fn": bands,
            "largest_multiplier": float(np.nanmax(mu)),
            "frequency_of_largest_over_fn": float(freqs[int(np.nanargmax(mu))] / fn),
            "no_non_impact_orbit_at_over_fn": missing}


def thresholds(client, out):
    alphas = np.round(np.linspace(0.98, 1.06, 81), 4)
    summary, fig = {}, plt.figure(figsize=(7, 3.5))
    codes = {"no_contact": 0, "non_impact": 1, "single_sided_driving": 2,
             "single_sided_driven": 3, "double_sided": 4}
    for row, hz in enumerate((20.0, 1000.0)):
        for with_wave in (False, True):
            inputs = dict(frequency_hz=hz)
            if with_wave:
                inputs.update(WAVE, mesh_frequency_hz=ORDERS * hz)
            points = client.sweep("load_ratio", values=list(alphas), **inputs)
            status = [p.get("status", "invalid") for p in points]
            first = next((a for a, s in zip(alphas, status) if s == "non_impact"), None)
            name = f"{int(hz)}hz_{'wave' if with_wave else 'constant'}"
            summary[name] = {"first_non_impact_alpha": None if first is None else float(first)}
            plt.plot(alphas, [codes.get(s, -1) + 0.06 * with_wave for s in status],
                     ls="-" if with_wave else ":", marker=".",
                     label=f"{hz:g} Hz, {'wave' if with_wave else 'constant k_m'}")
            write_columns(out / f"threshold_{name}.csv",
                          {"load_ratio": alphas,
                           "status_code": np.asarray([codes.get(s, -1) for s in status])})
    plt.yticks(list(codes.values()), list(codes.keys()), fontsize=7)
    plt.xlabel("alpha = F_m / F_p")
    plt.legend(fontsize=7)
    plt.title(f"impact status, mesh at {ORDERS} forcing orders")
    plt.tight_layout()
    plt.savefig(out / "paper_thresholds.png", dpi=DPI)
    plt.close()
    return summary


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--address", default="127.0.0.1:50051")
    parser.add_argument("--out", default="mesh-figures")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    with Client(args.address, timeout_s=600) as client:
        summary = {"stiffness_under_history": stiffness_under_history(client, out),
                   "tongues": tongues(client, out),
                   "thresholds": thresholds(client, out)}
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
