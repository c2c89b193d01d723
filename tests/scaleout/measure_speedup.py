"""The sharded sweep's speed-up over one replica, measured side by side on this machine.

    /usr/bin/python3 tests/scaleout/measure_speedup.py [--steps 600] [--runs 5] [--workers N]

Starts one gearrattle-server and, separately, three replicas, all with --cache none (so
that every run computes every point), then alternates the two timings `--runs` times:
`gearrattle sweep` of one load_ratio grid against the single server, and the same sweep
with `--shards 3` over the three replicas. Prints every wall time, the medians and their
ratio. Binaries: build/release/bin (or GEARRATTLE_SERVER_BIN / GEARRATTLE_CLI_BIN). Hold
the build lock while it runs on a shared machine (flock /tmp/gearrattle-build.lock ...).
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cluster import Replica, default_binary, ipv4_target  # noqa: E402


def timed_sweep(cli, target, steps, shards):
    command = [cli, "--server", target, "sweep", "--param", "load_ratio", "--from", "0.3",
               "--to", "1.05", "--steps", str(steps), "--shards", str(shards)]
    start = time.monotonic()
    result = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    elapsed = time.monotonic() - start
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed: {result.stderr}")
    return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--workers", type=int, default=0,
                        help="solver threads per server (default: the server's, all cores)")
    arguments = parser.parse_args()
    flags = ["--workers", str(arguments.workers)] if arguments.workers > 0 else []
    cli = default_binary("gearrattle")
    with tempfile.TemporaryDirectory(prefix="gearrattle-speedup-") as directory:
        servers = [Replica("none", os.path.join(directory, f"server{i}.log"), flags)
                   for i in range(4)]
        try:
            for server in servers:
                server.start()
            single, replicas = servers[0].address, ipv4_target(servers[1:])
            timed_sweep(cli, single, 20, 1)  # warm up both sides (page cache, connections)
            timed_sweep(cli, replicas, 20, 3)
            one, three = [], []
            for _ in range(arguments.runs):
                one.append(timed_sweep(cli, single, arguments.steps, 1))
                three.append(timed_sweep(cli, replicas, arguments.steps, 3))
        finally:
            for server in servers:
                server.stop()
    print(f"{arguments.steps}-point sweep, workers per server: "
          f"{arguments.workers or 'default (all cores)'}, {os.cpu_count()} cores")
    print("1 replica          s: " + " ".join(f"{t:.3f}" for t in one))
    print("3 replicas, 3 shards s: " + " ".join(f"{t:.3f}" for t in three))
    m1, m3 = statistics.median(one), statistics.median(three)
    print(f"medians: 1 replica {m1:.3f} s, 3 replicas {m3:.3f} s, speed-up {m1 / m3:.2f}x")


if __name__ == "__main__":
    main()
