"""The command line shared by the figure scripts that compute through the service and
draw from their CSVs (dynamics_figures, system_figures): --address, --out, --plot-only."""

import argparse
import json
from pathlib import Path

from gearrattle.client import Client


def run_figure_script(argv, prog, doc, default_out, compute, plot):
    """compute(client, out) -> summary dict (written as out/summary.json and printed);
    plot(out) draws the PNGs from the CSVs in out. Returns the exit code."""
    parser = argparse.ArgumentParser(prog=prog, description=doc.split("\n\n")[1])
    parser.add_argument("--address", default=None, help="HOST:PORT of the server")
    parser.add_argument("--out", default=default_out, help="output directory")
    parser.add_argument("--plot-only", action="store_true", help="redraw from the CSVs")
    args = parser.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if not args.plot_only:
        with Client(args.address, timeout_s=600) as client:
            summary = compute(client, out)
        (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
        print(json.dumps(summary, indent=1))
    plot(out)
    return 0
