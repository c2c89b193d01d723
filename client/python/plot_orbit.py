#!/usr/bin/env python3
"""Draw one steady period of the gear pair for both damping laws (GSND: damping only in
contact; GSLD: damping always) to a PNG: dynamic transmission error x, acceleration a,
damping force and stiffness force against t / T, with the backlash band |x| < b shaded.

    PYTHONPATH=build/release/python:client/python \\
        python3 client/python/plot_orbit.py --load-ratio 0.5 --output out/orbit.png
"""

import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")  # files only: no display needed, none expected
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gearrattle import Client  # noqa: E402

LAWS = (("nonlinear", "GSND (damping in contact only)", "tab:blue"),
        ("linear", "GSLD (damping always)", "tab:orange"))


def parse_arguments(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--server", default=None, help="HOST:PORT (default $GEARRATTLE_SERVER)")
    parser.add_argument("--load-ratio", type=float, default=None, help="alpha (default 0.5)")
    parser.add_argument("--frequency-hz", type=float, default=None, help="default 20")
    parser.add_argument("--mean-force", type=float, default=None, help="F_m (N), default 600")
    parser.add_argument("--samples-per-period", type=int, default=8192,
                        help="orbit samples per period (server limit 8192): the contact "
                        "oscillations last ~1/w_n, a few hundredths of T at 20 Hz")
    parser.add_argument("--max-multiplicity", type=int, default=4,
                        help="largest period-k orbit looked for (default 4: the server "
                        "limits k * samples per period + 1 to 65536)")
    parser.add_argument("--output", default="orbit.png", help="PNG file to write")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_arguments(argv)
    params = {"load_ratio": args.load_ratio, "frequency_hz": args.frequency_hz,
              "mean_force": args.mean_force}
    figure, axes = plt.subplots(4, 1, sharex=True, figsize=(8, 9))
    with Client(args.server) as client:
        for law, label, colour in LAWS:
            steady = client.steady(include_orbit=True, damping=law,
                                         samples_per_period=args.samples_per_period,
                                   max_multiplicity=args.max_multiplicity, **params)
            orbit = steady["orbit"]
            period = steady["resolved"]["period_s"]
            phase = orbit["t_s"] / period
            legend = f"{label}: {steady['status']}, k={steady['multiplicity']}"
            axes[0].plot(phase, orbit["x_m"] * 1e6, color=colour, label=legend)
            axes[1].plot(phase, orbit["a_m_s2"], color=colour)
            axes[2].plot(phase, orbit["damping_force_n"], color=colour)
            axes[3].plot(phase, orbit["stiffness_force_n"], color=colour)
        b_um = steady["resolved"]["half_backlash_m"] * 1e6
        alpha = steady["resolved"]["load_ratio"]
    axes[0].axhspan(-b_um, b_um, color="0.9", zorder=0, label="free flight |x| < b")
    axes[0].set_ylabel("x (um)")
    axes[1].set_ylabel("a (m/s$^2$)")
    axes[2].set_ylabel("damping force (N)")
    axes[3].set_ylabel("stiffness force (N)")
    axes[3].set_xlabel("t / T over one steady orbit")
    axes[0].legend(loc="lower left", fontsize=8)
    figure.suptitle(f"Steady orbit, load ratio alpha = {alpha:g}")
    figure.tight_layout()
    figure.savefig(args.output, dpi=120)
    print(args.output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
