#!/usr/bin/python3
"""Load tool: N concurrent clients against a real gearrattle-server for a bounded time.

Each client loops over a weighted mix of calls until the duration ends:
  steady_hot    SteadyState from a small pool of inputs (cache hits after the first)
  steady_cold   SteadyState with fresh inputs (a computation and a cache write)
  simulate      a short Simulate stream, read to its end
  sweep         a small Sweep, half hot and half fresh points
  cancel        a long Sweep or Simulate cancelled by the client after a few ms
  describe      Describe
Every call's status is checked against what its kind allows (OK; CANCELLED only for
"cancel"); anything else is an unexpected error. The server's RSS is sampled every
0.5 s. At the end the tool prints one table and, with --json, writes the figures.

  /usr/bin/python3 tests/load/load_tool.py --clients 32 --duration 600 --json out.json

By default it starts its own server (build/release/bin/gearrattle-server, a fresh
SQLite cache in a temporary directory). Exit status 0 when there was no unexpected
error and the RSS stayed under --max-rss-mb; 1 otherwise.
"""

import argparse
import json
import os
import random
import statistics
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "fault"))

import grpc  # noqa: E402

from fault_support import (KillableServer, pb, server_binary, steady_request,  # noqa: E402
                           stub, sweep_request)

# Relative weights of the call kinds; cancellations and sweeps are the heavy ones.
MIX = {"steady_hot": 30, "steady_cold": 15, "simulate": 20, "sweep": 10, "cancel": 15,
       "describe": 10}
HOT_POOL = [round(0.4 + 0.05 * k, 3) for k in range(20)]
TIMEOUT_S = 60.0  # per call: far above any call of the mix; hitting it is an error


def fresh_ratio(rng):
    return 0.3 + 1.5 * rng.random()  # a key no one asked for before (2^-53 collisions)


def simulate_request(t_end_s, load_ratio):
    request = pb.SimulateRequest(model=pb.ModelSpec(), t_end_s=t_end_s, sample_dt_s=1e-4)
    request.model.loading.forces.load_ratio = load_ratio
    return request


class Recorder:
    def __init__(self):
        self.lock = threading.Lock()
        self.latency_ms = {kind: [] for kind in MIX}
        self.errors = []

    def record(self, kind, seconds, error=None):
        with self.lock:
            self.latency_ms[kind].append(seconds * 1000.0)
            if error is not None and len(self.errors) < 1000:
                self.errors.append(f"{kind}: {error}")

    def error_count(self):
        with self.lock:
            return len(self.errors)


def run_call(kind, gearrattle, rng):
    """Runs one call of `kind`; returns None or a description of what went wrong."""
    if kind == "steady_hot":
        gearrattle.SteadyState(steady_request(rng.choice(HOT_POOL)), timeout=TIMEOUT_S)
    elif kind == "steady_cold":
        response = gearrattle.SteadyState(steady_request(fresh_ratio(rng)), timeout=TIMEOUT_S)
        if response.cache_hit:
            return "a fresh input was served from the cache"
    elif kind == "simulate":
        messages = list(gearrattle.Simulate(simulate_request(0.02, rng.choice(HOT_POOL)),
                                            timeout=TIMEOUT_S))
        if not messages or not messages[-1].HasField("summary"):
            return "simulate stream ended without its summary"
    elif kind == "sweep":
        values = rng.sample(HOT_POOL, 3) + [fresh_ratio(rng) for _ in range(3)]
        points = list(gearrattle.Sweep(sweep_request(values), timeout=TIMEOUT_S))
        if sorted(point.index for point in points) != list(range(len(values))):
            return f"sweep returned {len(points)} of {len(values)} points"
    elif kind == "cancel":
        if rng.random() < 0.5:
            call = gearrattle.Sweep(sweep_request([fresh_ratio(rng) for _ in range(400)]),
                                    timeout=TIMEOUT_S)
        else:
            call = gearrattle.Simulate(simulate_request(50.0, fresh_ratio(rng)),
                                       timeout=TIMEOUT_S)
        threading.Timer(rng.uniform(0.005, 0.05), call.cancel).start()
        try:
            for _ in call:
                pass
        except grpc.RpcError as error:
            if error.code() == grpc.StatusCode.CANCELLED:
                return None
            raise
        return "a cancelled call ended normally"
    elif kind == "describe":
        gearrattle.Describe(pb.DescribeRequest(), timeout=TIMEOUT_S)
    return None


def client_loop(address, seed, stop_at, recorder):
    rng = random.Random(seed)
    kinds, weights = list(MIX), list(MIX.values())
    channel, gearrattle = stub(address)
    with channel:
        while time.monotonic() < stop_at:
            kind = rng.choices(kinds, weights)[0]
            start = time.monotonic()
            try:
                problem = run_call(kind, gearrattle, rng)
            except grpc.RpcError as error:
                problem = f"{error.code().name}: {error.details()}"
            except Exception as error:  # noqa: BLE001 - any failure is an error to report
                problem = repr(error)
            recorder.record(kind, time.monotonic() - start, problem)


def rss_mb(pid):
    try:
        with open(f"/proc/{pid}/status", encoding="ascii") as status:
            for line in status:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def percentile(sorted_values, fraction):
    if not sorted_values:
        return float("nan")
    index = min(len(sorted_values) - 1, int(round(fraction * (len(sorted_values) - 1))))
    return sorted_values[index]


def run(clients, duration_s, seed, workdir, server_args=()):
    server = KillableServer(server_binary(), os.path.join(workdir, "steady.sqlite"),
                            os.path.join(workdir, "server.log"),
                            extra_args=["--log-level", "warn", *server_args])
    server.start()
    recorder = Recorder()
    rss = []
    try:
        stop_at = time.monotonic() + duration_s
        threads = [threading.Thread(target=client_loop,
                                    args=(server.address, seed * 1000 + i, stop_at, recorder))
                   for i in range(clients)]
        started = time.monotonic()
        for thread in threads:
            thread.start()
        while any(thread.is_alive() for thread in threads):
            sample = rss_mb(server.pid)
            if sample is not None:
                rss.append((time.monotonic() - started, sample))
            time.sleep(0.5)
        for thread in threads:
            thread.join()
        elapsed = time.monotonic() - started
        alive = server.process.poll() is None
    finally:
        server.stop()
    kinds = {}
    for kind, values in recorder.latency_ms.items():
        values = sorted(values)
        kinds[kind] = {"calls": len(values), "p50_ms": percentile(values, 0.50),
                       "p90_ms": percentile(values, 0.90), "p99_ms": percentile(values, 0.99),
                       "max_ms": values[-1] if values else float("nan")}
    everything = sorted(v for values in recorder.latency_ms.values() for v in values)
    rss_values = [value for _, value in rss]
    half = [value for t, value in rss if t >= elapsed / 2]
    return {
        "clients": clients, "duration_s": round(elapsed, 1), "seed": seed,
        "calls": len(everything), "calls_per_s": len(everything) / elapsed,
        "unexpected_errors": len(recorder.errors), "first_errors": recorder.errors[:10],
        "p50_ms": percentile(everything, 0.50), "p99_ms": percentile(everything, 0.99),
        "kinds": kinds, "server_alive_at_end": alive,
        "rss_mb": {"first": rss_values[0] if rss_values else None,
                   "peak": max(rss_values) if rss_values else None,
                   "peak_first_half": max((v for t, v in rss if t < elapsed / 2), default=None),
                   "peak_second_half": max(half, default=None),
                   "last": rss_values[-1] if rss_values else None,
                   "median": statistics.median(rss_values) if rss_values else None},
    }


def print_report(report, out=sys.stdout):
    print(f"{report['clients']} clients, {report['duration_s']} s: {report['calls']} calls "
          f"({report['calls_per_s']:.1f}/s), {report['unexpected_errors']} unexpected errors, "
          f"p50 {report['p50_ms']:.1f} ms, p99 {report['p99_ms']:.1f} ms", file=out)
    print(f"{'kind':<12} {'calls':>7} {'p50 ms':>9} {'p90 ms':>9} {'p99 ms':>9} {'max ms':>9}",
          file=out)
    for kind, figures in report["kinds"].items():
        print(f"{kind:<12} {figures['calls']:>7} {figures['p50_ms']:>9.1f} "
              f"{figures['p90_ms']:>9.1f} {figures['p99_ms']:>9.1f} {figures['max_ms']:>9.1f}",
              file=out)
    rss = report["rss_mb"]
    print(f"server RSS MB: first {rss['first']:.1f}, peak {rss['peak']:.1f} (first half "
          f"{rss['peak_first_half']:.1f}, second half {rss['peak_second_half']:.1f}), "
          f"last {rss['last']:.1f}", file=out)
    for error in report["first_errors"]:
        print(f"  error: {error}", file=out)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--clients", type=int, default=8)
    parser.add_argument("--duration", type=float, default=20.0, help="seconds")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--max-rss-mb", type=float, default=400.0)
    parser.add_argument("--json", help="also write the figures to this file")
    parser.add_argument("server_args", nargs="*", help="extra gearrattle-server flags (after --)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="gearrattle-load-") as workdir:
        report = run(args.clients, args.duration, args.seed, workdir, args.server_args)
    print_report(report)
    if args.json:
        with open(args.json, "w", encoding="utf-8") as out:
            json.dump(report, out, indent=2)
    ok = (report["unexpected_errors"] == 0 and report["server_alive_at_end"]
          and report["rss_mb"]["peak"] is not None and report["rss_mb"]["peak"] <= args.max_rss_mb)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
