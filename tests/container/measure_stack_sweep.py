"""The Compose stack's sharded sweep against one host-built server, side by side.

    /usr/bin/python3 tests/container/measure_stack_sweep.py [--steps 600] [--runs 5]
        [--test-settings]

Needs the images of scripts/run-container-tests.sh (it builds them) and root. Starts
docker/compose.yaml under podman-compose as it is (three replicas with their default
worker count and memory LRU, Redis, HAProxy; with --test-settings also
tests/container/compose.test.yaml: one worker per replica, no LRU) and one host server
with --cache none, then alternates `--runs` times: `gearrattle sweep` against the host
server, and the same sweep with `--shards 3` through the balancer. Every run sweeps a
grid of its own (the start moves by 1e-9 per run), so that no point comes from a cache
on either side. Prints every wall time and the medians; stops everything at the end.
"""

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import podman  # noqa: E402
from stack import COMPOSE_FILE, REPO, TEST_SETTINGS, running_stack  # noqa: E402

sys.path.insert(0, os.path.join(REPO, "tests", "scaleout"))
from cluster import Replica, default_binary  # noqa: E402


def timed_sweep(cli, target, start, steps, shards):
    command = [cli, "--server", target, "sweep", "--param", "load_ratio",
               "--from", repr(start), "--to", "1.05", "--steps", str(steps),
               "--shards", str(shards)]
    begun = time.monotonic()
    result = subprocess.run(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    elapsed = time.monotonic() - begun
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} failed: {result.stderr}")
    return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=600)
    parser.add_argument("--runs", type=int, default=5)
    parser.add_argument("--test-settings", action="store_true",
                        help="also tests/container/compose.test.yaml (1 worker, no LRU)")
    arguments = parser.parse_args()
    cli = default_binary("gearrattle")
    files = [COMPOSE_FILE] + ([TEST_SETTINGS] if arguments.test_settings else [])
    with tempfile.TemporaryDirectory(prefix="gearrattle-stack-sweep-") as directory, \
            Replica("none", os.path.join(directory, "single.log")) as single, \
            running_stack(podman.PREFIX, files, cli) as stack:
        timed_sweep(cli, single.address, 0.2, 20, 1)  # warm up both sides
        timed_sweep(cli, stack.address, 0.2, 20, 3)
        one, three = [], []
        for run in range(arguments.runs):
            start = 0.3 + 1e-9 * (run + 1)
            one.append(timed_sweep(cli, single.address, start, arguments.steps, 1))
            three.append(timed_sweep(cli, stack.address, start, arguments.steps, 3))
    settings = "compose.yaml + compose.test.yaml" if arguments.test_settings else "compose.yaml"
    print(f"{arguments.steps}-point sweep, stack: {settings}, {os.cpu_count()} cores")
    print("1 host server              s: " + " ".join(f"{t:.3f}" for t in one))
    print("stack, 3 shards via HAProxy s: " + " ".join(f"{t:.3f}" for t in three))
    m1, m3 = statistics.median(one), statistics.median(three)
    print(f"medians: host server {m1:.3f} s, stack {m3:.3f} s, ratio {m1 / m3:.2f}x")


if __name__ == "__main__":
    main()
