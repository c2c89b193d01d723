#!/usr/bin/python3
"""The idler train's exact steady state (gearrattle-bench IdlerTrainSteadyState) beside the
scipy peer's (bench/peers/scipy_system_peer.py, DOP853 at rtol 1e-12 with stop events), in
one invocation, with the strobe states compared; prints one JSON object.

    /usr/bin/python3 bench/peers/run_system_peers.py [--build-dir build/release]
"""

import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SYSTEM = os.path.join(ROOT, "examples", "systems", "idler_train.json")
FREQUENCY_HZ = 2400.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default=os.path.join(ROOT, "build", "release"))
    parser.add_argument("--repetitions", type=int, default=5)
    parser.add_argument("--peer-repetitions", type=int, default=3)
    args = parser.parse_args()
    bench = os.path.join(args.build_dir, "bin", "gearrattle-bench")
    out = subprocess.run([bench, "--benchmark_filter=^IdlerTrain",
                          f"--benchmark_repetitions={args.repetitions}",
                          "--benchmark_report_aggregates_only=true", "--benchmark_format=json"],
                         check=True, capture_output=True, text=True).stdout
    ours = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("aggregate_name") == "median":
            scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[b["time_unit"]]
            ours[b["run_name"]] = b["real_time"] * scale
    peer = json.loads(subprocess.run(
        ["/usr/bin/python3", os.path.join(HERE, "scipy_system_peer.py"), SYSTEM,
         "--frequency-hz", str(FREQUENCY_HZ), "--repetitions", str(args.peer_repetitions),
         "--json"], check=True, capture_output=True, text=True).stdout)
    exact = ours["IdlerTrainSteadyState/exact"]
    plain = ours.get("IdlerTrainSteadyState/exact_plain")
    result = {"gearrattle_exact_s": exact, "gearrattle_cvode_s": ours["IdlerTrainSteadyState/cvode"],
              "gearrattle_exact_plain_iteration_s": plain,
              "ratio_scipy_over_exact_plain": peer["median_s"] / plain if plain else None,
              "continuation_200_points_s": ours.get("IdlerTrainContinuation"),
              "scipy_dop853_s": peer["median_s"], "scipy_periods": peer["periods"],
              "ratio_scipy_over_exact": peer["median_s"] / exact,
              "ratio_scipy_over_cvode": peer["median_s"] / ours["IdlerTrainSteadyState/cvode"],
              "scipy_strobe_state": peer["strobe_state"]}
    print(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
