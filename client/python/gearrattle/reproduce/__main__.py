"""python3 -m gearrattle.reproduce --address HOST:PORT [--out DIR]

Against a running gearrattle-server: computes the data of the paper's figures 4-14 and
of the status thresholds, writes each table as CSV under DIR/figures/ and draws the PNG of
each from its CSV; prints the paper's six cases and the thresholds at 20 Hz.
--plot-only redraws the PNGs from CSVs already there, without a server.
"""

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path

from gearrattle.client import Client
from gearrattle.reproduce import figures, paper
from gearrattle.reproduce.csv_tables import write_columns


def parse_arguments(argv):
    parser = argparse.ArgumentParser(prog="python3 -m gearrattle.reproduce",
                                     description=__doc__.split("\n\n")[1])
    parser.add_argument("--address", default=None,
                        help="HOST:PORT of the server (default $GEARRATTLE_SERVER or "
                             "127.0.0.1:50051)")
    parser.add_argument("--out", default="out", help="output directory (default out); "
                        "figures and CSVs go to OUT/figures")
    parser.add_argument("--plot-only", action="store_true",
                        help="redraw the PNGs from the CSVs in OUT/figures; no server needed")
    parser.add_argument("--timeout", type=float, default=300.0,
                        help="deadline of each call in seconds (default 300)")
    return parser.parse_args(argv)


def _orbit_stems(alpha, orbit_fig, envelope_fig, forces_fig):
    return {"orbit": f"fig{orbit_fig:02d}_orbit_alpha_{alpha:g}",
            "envelope": envelope_fig and f"fig{envelope_fig:02d}_envelope_alpha_{alpha:g}",
            "forces": forces_fig and f"fig{forces_fig:02d}_forces_alpha_{alpha:g}"}


def compute(client, directory, log):
    """Asks the server for every table and writes it; returns the summary dict."""
    summary = {"server": client.address}
    steadies_by_alpha = {}
    for alpha, orbit_fig, envelope_fig, forces_fig in paper.ORBIT_CASES:
        stems = _orbit_stems(alpha, orbit_fig, envelope_fig, forces_fig)
        table, steadies = paper.orbit_table(client, alpha)
        steadies_by_alpha[alpha] = steadies
        write_columns(directory / f"{stems['orbit']}.csv", table)
        if stems["forces"]:
            write_columns(directory / f"{stems['forces']}.csv", table)
        if stems["envelope"]:
            write_columns(directory / f"{stems['envelope']}.csv", paper.envelope_table(steadies))
        log(f"steady period alpha = {alpha:g}: done")
    cases = paper.case_summary(steadies_by_alpha)
    write_columns(directory / "paper_cases.csv", cases)
    model = steadies_by_alpha[0.5]["nonlinear"]["resolved"]
    summary["half_backlash_m"] = model["half_backlash_m"]
    summary["mass_kg"] = model["mass_kg"]
    summary["period_s"] = model["period_s"]

    for figure, (stem, parameter, values, _) in paper.SWEEPS.items():
        started = time.monotonic()
        table = paper.sweep_table(client, parameter, values)
        if parameter == "mesh_stiffness_n_per_m":
            # The acceleration in units of b w_n^2 (w_n = sqrt(k_m / m_e)): the scale of a
            # model written in dimensionless time w_n t, for comparison with the paper.
            for part in ("max", "min"):
                table[f"a_over_b_wn2_{part}"] = [
                    a / (model["half_backlash_m"] * k / model["mass_kg"])
                    for a, k in zip(table[f"a_{part}_m_s2"], table[parameter])]
        write_columns(directory / f"{stem}.csv", table)
        log(f"fig. {figure} sweep over {parameter} ({len(values)} points x 2 laws): "
            f"{time.monotonic() - started:.1f} s")

    started = time.monotonic()
    limits = paper.threshold_table(client)
    write_columns(directory / "thresholds_frequency.csv", limits)
    write_columns(directory / "fig11_thresholds.csv", limits)
    log(f"thresholds at {len(paper.THRESHOLD_FREQUENCIES_HZ)} frequencies: "
        f"{time.monotonic() - started:.1f} s")
    summary["cases"] = cases
    summary["thresholds"] = limits
    return summary


def draw(directory, summary):
    half_backlash_m = summary["half_backlash_m"]
    for alpha, orbit_fig, envelope_fig, forces_fig in paper.ORBIT_CASES:
        stems = _orbit_stems(alpha, orbit_fig, envelope_fig, forces_fig)
        figures.orbit_figure(directory / f"{stems['orbit']}.csv",
                             directory / f"{stems['orbit']}.png", alpha, orbit_fig,
                             half_backlash_m)
        if stems["envelope"]:
            figures.envelope_figure(directory / f"{stems['envelope']}.csv",
                                    directory / f"{stems['envelope']}.png", alpha, envelope_fig,
                                    half_backlash_m, summary["period_s"])
        if stems["forces"]:
            figures.forces_figure(directory / f"{stems['forces']}.csv",
                                  directory / f"{stems['forces']}.png", alpha, forces_fig)
    for figure, (stem, parameter, _, label) in paper.SWEEPS.items():
        if figure == 11:
            figures.load_ratio_figure(directory / f"{stem}.csv",
                                      directory / "fig11_thresholds.csv",
                                      directory / f"{stem}.png")
        else:
            extra = (("a_over_b_wn2", "acceleration / (b w_n^2) (dimensionless)")
                     if figure == 13 else None)
            figures.parameter_figure(directory / f"{stem}.csv", directory / f"{stem}.png",
                                     parameter, label, figure, extra)
    figures.thresholds_figure(directory / "thresholds_frequency.csv",
                              directory / "thresholds_frequency.png")


def _print_summary(summary):
    cases = summary["cases"]
    print("damping    alpha  status                x_max(um) x_min(um) a_max(m/s^2) "
          "a_min(m/s^2) entries +/-")
    for i in range(len(cases["damping"])):
        print(f"{cases['damping'][i]:<10} {cases['load_ratio'][i]:<6g} {cases['status'][i]:<21} "
              f"{cases['x_max_m'][i] * 1e6:9.3f} {cases['x_min_m'][i] * 1e6:9.3f} "
              f"{cases['a_max_m_s2'][i]:12.5g} {cases['a_min_m_s2'][i]:12.5g} "
              f"{cases['entries_driving'][i]}/{cases['entries_driven'][i]}")
    limits = summary["thresholds"]
    print("damping    f (Hz)  alpha double->single  alpha single->non-impact  H(r)")
    for i in range(len(limits["damping"])):
        print(f"{limits['damping'][i]:<10} {limits['frequency_hz'][i]:<7g} "
              f"{limits['alpha_double_to_single'][i]:<21.9f} "
              f"{limits['alpha_single_to_non_impact'][i]:<25.9f} "
              f"{limits['linear_amplification'][i]:.9f} {limits['note'][i]}")


def main(argv=None):
    arguments = parse_arguments(sys.argv[1:] if argv is None else argv)
    directory = Path(arguments.out) / "figures"
    directory.mkdir(parents=True, exist_ok=True)
    summary_path = directory / "summary.json"

    def log(text):
        print(f"reproduce: {text}", file=sys.stderr, flush=True)

    if arguments.plot_only:
        summary = json.loads(summary_path.read_text(encoding="utf-8"))
    else:
        with Client(arguments.address, timeout_s=arguments.timeout) as client:
            log(f"server {client.address}: {client.health()}")
            summary = compute(client, directory, log)
        summary_path.write_text(json.dumps(summary, indent=1, default=_jsonable) + "\n",
                                encoding="utf-8")
    draw(directory, summary)
    _print_summary(summary)
    log(f"figures and their CSV data in {directory}{os.sep}")
    return 0


def _jsonable(value):
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, float) and math.isnan(value):
        return None
    raise TypeError(f"not JSON: {type(value)}")


if __name__ == "__main__":
    sys.exit(main())
