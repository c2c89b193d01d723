#!/usr/bin/python3
"""Runs GearRattle and its peers on the six paper cases in one invocation and prints, per
case, the wall time of a steady state, the accuracy against GearRattle's exact solver and
the ratio of the times.

    /usr/bin/python3 bench/peers/run_peers.py [--build-dir build/release] [--no-octave]

- GearRattle: `gearrattle-bench` (BM_PaperCase medians, --repetitions runs each) for the
  exact and the CVODE solver, and `gearrattle-bench --peer-orbits` for the orbits.
- scipy: bench/peers/scipy_peer.py (solve_ivp DOP853, rtol 1e-12), median of
  --peer-repetitions solves per case.
- Octave: bench/peers/ode23s_peer.m (ode23s, as the paper), one solve per case (it is
  slow). Skipped with --no-octave or when octave-cli is missing.

Accuracy: max over the steady period of |x_peer(t_j) - x_exact(t_j)| / b, t_j = j T / 2048
from the converged strobe point. Time: one steady state from rest, metrics included.
Needs /usr/bin/python3 with scipy (Debian: python3-scipy) and, for the ode23s column,
octave-cli (Debian: octave). --install runs apt-get for whichever is missing.
"""

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
CASES = [(law, alpha) for law in ("nonlinear", "linear") for alpha in ("0.5", "0.996", "2")]


def run(cmd, **kwargs):
    print("+ " + " ".join(cmd), file=sys.stderr, flush=True)
    return subprocess.run(cmd, check=True, **kwargs)


def install_missing(want_octave):
    packages = []
    if subprocess.run(["/usr/bin/python3", "-c", "import scipy"],
                      capture_output=True).returncode != 0:
        packages.append("python3-scipy")
    if want_octave and shutil.which("octave-cli") is None:
        packages.append("octave")
    if packages:
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        run(["apt-get", "install", "-y", "--no-install-recommends"] + packages, env=env)


def our_medians(bench, repetitions):
    """Median wall seconds of BM_PaperCase/<solver>/<law>/<alpha>."""
    out = run([bench, "--benchmark_filter=^BM_PaperCase/",
               f"--benchmark_repetitions={repetitions}",
               "--benchmark_report_aggregates_only=true", "--benchmark_min_time=0.2",
               "--benchmark_format=json"], capture_output=True, text=True).stdout
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}
    medians = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") != "median":
            continue
        _, solver, law, alpha = b["run_name"].split("/")
        medians[(solver, law, alpha)] = b["real_time"] * scale[b["time_unit"]]
    return medians


def max_error_over_b(x, reference, b):
    pairs = [(p, q) for p, q in zip(x, reference) if p is not None]
    if len(pairs) != len(reference):
        return float("nan")  # a peer that left grid points out is not comparable
    return max(abs(p - q) for p, q in pairs) / b


def main(argv):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build-dir", default=os.path.join(ROOT, "build", "release"))
    ap.add_argument("--repetitions", type=int, default=5,
                    help="benchmark repetitions of gearrattle-bench (median; default 5)")
    ap.add_argument("--peer-repetitions", type=int, default=3,
                    help="solves per case of the scipy peer (median; default 3)")
    ap.add_argument("--octave-rtol", type=float, default=1e-6,
                    help="RelTol of ode23s (default 1e-6; AbsTol = RelTol b)")
    ap.add_argument("--no-octave", action="store_true", help="skip the ode23s peer")
    ap.add_argument("--install", action="store_true",
                    help="apt-get install python3-scipy / octave if missing")
    ap.add_argument("--json-out", metavar="PATH", help="also write the table as JSON")
    args = ap.parse_args(argv)

    bench = os.path.join(args.build_dir, "bin", "gearrattle-bench")
    if not os.access(bench, os.X_OK):
        sys.exit(f"{bench} not found: cmake --preset release && "
                 "cmake --build build/release --target gearrattle-bench")
    if args.install:
        install_missing(not args.no_octave)
    with_octave = not args.no_octave and shutil.which("octave-cli") is not None
    if not args.no_octave and not with_octave:
        print("octave-cli not found (apt-get install octave, or --install): no ode23s column",
              file=sys.stderr)

    tmp = tempfile.mkdtemp(prefix="gearrattle-peers-")
    try:
        medians = our_medians(bench, args.repetitions)
        run([bench, f"--peer-orbits={tmp}/orbits.json"])
        run(["/usr/bin/python3", os.path.join(HERE, "scipy_peer.py"),
             f"--repetitions={args.peer_repetitions}", f"--json-out={tmp}/scipy.json"],
            stdout=subprocess.DEVNULL)
        if with_octave:
            run(["octave-cli", "--no-gui", "-q", os.path.join(HERE, "ode23s_peer.m"),
                 f"{tmp}/octave.json", repr(args.octave_rtol)], stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL)
        with open(f"{tmp}/orbits.json") as f:
            ours = {(c["solver"], c["damping"], c["alpha"]): c for c in json.load(f)["cases"]}
        with open(f"{tmp}/scipy.json") as f:
            scipy = {(c["damping"], f"{c['alpha']:g}"): c for c in json.load(f)["cases"]}
        octave = {}
        if with_octave:
            with open(f"{tmp}/octave.json") as f:
                cases = json.load(f)["cases"]
            cases = cases if isinstance(cases, list) else [cases]
            octave = {(c["damping"], f"{c['alpha']:g}"): c for c in cases}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)

    rows = []
    for law, alpha in CASES:
        exact = ours[("exact", law, alpha)]
        b = exact["half_backlash_m"]
        ref = exact["x_m"]
        row = {"damping": law, "alpha": alpha, "status": exact["status"],
               "entries": f"{exact['entries_driving']}/{exact['entries_driven']}",
               "exact_s": medians[("exact", law, alpha)],
               "cvode_s": medians[("cvode", law, alpha)],
               "cvode_err": max_error_over_b(ours[("cvode", law, alpha)]["x_m"], ref, b)}
        s = scipy[(law, alpha)]
        row.update(dop853_s=s["seconds"], dop853_err=max_error_over_b(s["grid_x_m"], ref, b),
                   dop853_entries=f"{s['entries_driving']}/{s['entries_driven']}")
        if (law, alpha) in octave:
            o = octave[(law, alpha)]
            row.update(ode23s_s=o["seconds"],
                       ode23s_err=max_error_over_b(o["grid_x_m"], ref, b),
                       ode23s_entries=f"{o['entries_driving']}/{o['entries_driven']}")
        rows.append(row)

    print(f"GearRattle medians of {args.repetitions} benchmark repetitions; DOP853 median of "
          f"{args.peer_repetitions} solves; ode23s one solve (RelTol {args.octave_rtol:g}).")
    print("err = max |x - x_exact| / b over the steady period; ratios = peer time / ours.")
    header = (f"{'case':<16} {'entries':>7} {'exact':>9} {'CVODE':>9} {'CVODE err':>9} "
              f"{'DOP853':>8} {'err':>8} {'/exact':>8} {'/CVODE':>7}")
    if octave:
        header += f" {'ode23s':>8} {'err':>8} {'/exact':>8} {'entries':>7}"
    print(header)
    for r in rows:
        line = (f"{r['damping'] + ' ' + r['alpha']:<16} {r['entries']:>7} "
                f"{r['exact_s'] * 1e3:7.3f}ms {r['cvode_s'] * 1e3:7.2f}ms {r['cvode_err']:9.1e} "
                f"{r['dop853_s']:7.3f}s {r['dop853_err']:8.1e} {r['dop853_s'] / r['exact_s']:8.0f} "
                f"{r['dop853_s'] / r['cvode_s']:7.0f}")
        if "ode23s_s" in r:
            line += (f" {r['ode23s_s']:7.2f}s {r['ode23s_err']:8.1e} "
                     f"{r['ode23s_s'] / r['exact_s']:8.0f} {r['ode23s_entries']:>7}")
        if r["dop853_entries"] != r["entries"]:
            line += f"  (DOP853 entries {r['dop853_entries']})"
        print(line)
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
