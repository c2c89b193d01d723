#!/usr/bin/python3
"""Server memory and solver throttling while a slow client reads a long Simulate stream.

Starts gearrattle-server as a process of its own, asks it for --samples samples of every
channel and reads them slowly (--read-delay-ms after each chunk), with one complete stop
of --stall-s seconds once a tenth of the stream has been read. Meanwhile it samples, from
/proc/<server pid>:

  status  VmRSS / VmHWM   resident memory now / at its peak
  stat    utime + stime   CPU time of the whole server

and from `ss -ti` (iproute2; skipped without it) the bytes the server's end of the
connection has sent (tcp_info bytes_sent), HTTP/2 framing included.

What it shows:
  memory   VmRSS growth over the server's resident size before the stream;
  throttle the server's CPU time during the stall (a solver that ran ahead of the
           client would keep a core busy all along) and the lead of the bytes the server
           sent over the bytes the client consumed (what sits in socket buffers and the
           client's HTTP/2 flow-control window, never the whole run).

With --check it exits 1 when a bound is exceeded. Run from the repository root:

  PYTHONPATH=build/release/python /usr/bin/python3 bench/stream_memory.py            # 10^8
  PYTHONPATH=build/release/python /usr/bin/python3 bench/stream_memory.py \\
      --samples 1000000 --check                                                      # short

Samples are taken every 10 us of simulated time (the default model, 20 Hz): 10^8 samples
are 1000 s, 20,000 forcing periods, exactly the server's default limit
(max_samples_per_simulation = 10^8); a longer run raises it with --max-samples.
"""

import argparse
import os
import re
import shutil
import signal
import subprocess
import sys
import time

import grpc

from gearrattle.v1 import gearrattle_pb2 as pb
from gearrattle.v1 import gearrattle_pb2_grpc as pb_grpc

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "e2e"))
from server_process import tied_to_parent  # noqa: E402

SAMPLE_DT_S = 1e-5
DEFAULT_MAX_SAMPLES = 100_000_000  # ServiceLimits::max_samples_per_simulation
CLOCK_TICK_S = 1.0 / os.sysconf("SC_CLK_TCK")


class ProcStats:
    """Reads the server's memory, CPU and written bytes from /proc."""

    def __init__(self, pid):
        self.pid = pid

    def _status_kib(self, field):
        with open(f"/proc/{self.pid}/status", encoding="ascii") as status:
            for line in status:
                if line.startswith(field + ":"):
                    return int(line.split()[1])
        raise RuntimeError(f"no {field} in /proc/{self.pid}/status")

    def rss_mib(self):
        return self._status_kib("VmRSS") / 1024.0

    def hwm_mib(self):
        return self._status_kib("VmHWM") / 1024.0

    def cpu_s(self):
        with open(f"/proc/{self.pid}/stat", encoding="ascii") as stat:
            # The command name may hold spaces: the fields are counted after its ")".
            fields = stat.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) * CLOCK_TICK_S  # utime, stime



class SentBytes:
    """Bytes sent by the server's end of its TCP connections, from `ss -ti`."""

    def __init__(self, address):
        self.port = address.rsplit(":", 1)[1]
        self.available = shutil.which("ss") is not None

    def __call__(self):
        if not self.available:
            return 0
        output = subprocess.run(
            ["ss", "-tinH", "state", "established", f"( sport = :{self.port} )"],
            capture_output=True, text=True, check=True).stdout
        return sum(int(value) for value in re.findall(r"bytes_sent:(\d+)", output))


def start_server(binary, extra_args):
    """gearrattle-server on 127.0.0.1, a free port; returns (process, address)."""
    command = [binary, "--listen", "127.0.0.1:0", "--cache", "none", "--workers", "2",
               "--log-level", "warn", *extra_args]
    # Tied to this script (setpriv --pdeathsig, as the e2e tests do): a run killed by a
    # test timeout leaves no server behind.
    process = subprocess.Popen(tied_to_parent(command), stdout=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 30.0
    for line in process.stdout:
        match = re.search(r"listening on (\S+:\d+)", line)
        if match:
            return process, match.group(1)
        if time.monotonic() > deadline:
            break
    process.kill()
    raise RuntimeError(f"{binary} did not report its address: {' '.join(command)}")


def stop_server(process):
    process.send_signal(signal.SIGTERM)
    try:
        process.wait(timeout=15)
    except subprocess.TimeoutExpired:
        process.kill()
        process.wait()


def simulate_request(samples):
    # The server sends floor(t_end / dt) + 1 samples, at k dt; half a step short of
    # `samples` steps keeps rounding away from the floor.
    return pb.SimulateRequest(t_end_s=(samples - 0.5) * SAMPLE_DT_S, sample_dt_s=SAMPLE_DT_S)


def read_stream(stub, request, stats, sent, args):
    """Reads the stream slowly; returns the measurements as a dict."""
    read_delay_s = args.read_delay_ms / 1000.0
    consumed_samples = 0
    consumed_bytes = 0
    peak_rss = 0.0
    max_lead = 0
    stall = None
    sent_start = sent()
    cpu_start = stats.cpu_s()
    wall_start = time.monotonic()
    expected = None
    stall_at = None
    summary = pb.SimulateSummary()
    for index, response in enumerate(stub.Simulate(request)):
        consumed_bytes += response.ByteSize()
        kind = response.WhichOneof("payload")
        if kind == "header":
            expected = response.header.expected_samples
            stall_at = expected // 10
        elif kind == "chunk":
            consumed_samples += len(response.chunk.samples.t_s)
        elif kind == "summary":
            summary = response.summary
        if index % 16 == 0:
            peak_rss = max(peak_rss, stats.rss_mib())
        if index % 64 == 0:  # ss is a process of its own: less often
            max_lead = max(max_lead, sent() - sent_start - consumed_bytes)
        if stall is None and stall_at is not None and consumed_samples >= stall_at:
            cpu_before, sent_before = stats.cpu_s(), sent()
            time.sleep(args.stall_s)
            stall = {"at_samples": consumed_samples,
                     "cpu_s": stats.cpu_s() - cpu_before,
                     "sent_bytes": sent() - sent_before,
                     "lead_bytes": sent() - sent_start - consumed_bytes,
                     "rss_mib": stats.rss_mib()}
            peak_rss = max(peak_rss, stall["rss_mib"])
            max_lead = max(max_lead, stall["lead_bytes"])
        if read_delay_s > 0 and kind == "chunk":
            time.sleep(read_delay_s)
    return {"expected": expected, "samples": consumed_samples, "bytes": consumed_bytes,
            "summary_samples": summary.samples, "wall_s": time.monotonic() - wall_start,
            "cpu_s": stats.cpu_s() - cpu_start, "peak_rss_mib": peak_rss,
            "max_lead_bytes": max_lead, "stall": stall}


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    parser.add_argument("--server", default=os.path.join(here, "..", "build", "release", "bin",
                                                         "gearrattle-server"))
    parser.add_argument("--samples", type=int, default=100_000_000)
    parser.add_argument("--read-delay-ms", type=float, default=2.0,
                        help="client pause after each chunk (4096 samples)")
    parser.add_argument("--stall-s", type=float, default=5.0,
                        help="one complete stop of the reader after a tenth of the stream")
    parser.add_argument("--check", action="store_true", help="exit 1 when a bound is exceeded")
    parser.add_argument("--max-growth-mib", type=float, default=64.0,
                        help="bound on VmRSS growth over the pre-stream baseline")
    # A server that ran ahead would spend the stall computing the other nine tenths of
    # the stream (about 0.13 s of CPU for 10^6 samples, minutes for 10^8); a waiting one
    # shows 0 to 10 ms, the resolution of /proc's CPU counters. 50 ms lies between.
    parser.add_argument("--max-stall-cpu-s", type=float, default=0.05,
                        help="bound on the server's CPU time during the stall")
    args = parser.parse_args()

    extra = []
    if args.samples > DEFAULT_MAX_SAMPLES:
        extra = ["--max-samples", str(args.samples)]
    process, address = start_server(args.server, extra)
    try:
        stats = ProcStats(process.pid)
        with grpc.insecure_channel(address) as channel:
            stub = pb_grpc.GearRattleStub(channel)
            # A short stream first, so that the baseline includes what any stream costs
            # once (threads, connection, allocator arenas): growth is what length adds.
            for _ in stub.Simulate(simulate_request(100_000)):
                pass
            baseline_rss = stats.rss_mib()
            baseline_hwm = stats.hwm_mib()
            sent = SentBytes(address)
            result = read_stream(stub, simulate_request(args.samples), stats, sent, args)
        final_hwm = stats.hwm_mib()
    finally:
        stop_server(process)

    stall = result["stall"]
    growth = max(result["peak_rss_mib"], final_hwm) - baseline_rss
    mb = result["bytes"] / 1e6
    print(f"server          {args.server} {' '.join(extra)}".rstrip())
    print(f"stream          {result['samples']} samples of every channel "
          f"({mb:.0f} MB of messages) in {result['wall_s']:.1f} s, "
          f"{result['samples'] / result['wall_s'] / 1e6:.2f} M samples/s; "
          f"read delay {args.read_delay_ms} ms per chunk")
    print(f"server RSS      baseline {baseline_rss:.1f} MiB (VmHWM {baseline_hwm:.1f}), "
          f"peak during the stream {result['peak_rss_mib']:.1f} MiB, VmHWM at the end "
          f"{final_hwm:.1f} MiB: growth {growth:.1f} MiB")
    print(f"server CPU      {result['cpu_s']:.2f} s over the stream's {result['wall_s']:.1f} s")
    print(f"stall           {args.stall_s:.1f} s at sample {stall['at_samples']}: server CPU "
          f"{stall['cpu_s'] * 1e3:.0f} ms, sent {stall['sent_bytes'] / 1e6:.2f} MB, "
          f"RSS {stall['rss_mib']:.1f} MiB")
    if sent.available:
        print(f"lead            server sent at most {result['max_lead_bytes'] / 1e6:.2f} MB more "
              f"than the client had read (of {mb:.0f} MB; {stall['lead_bytes'] / 1e6:.2f} MB "
              f"at the end of the stall)")
    else:
        print("lead            not measured: no `ss` (iproute2)")

    failures = []
    if result["samples"] != result["expected"] or result["summary_samples"] != result["expected"]:
        failures.append(f"read {result['samples']} samples, summary {result['summary_samples']}, "
                        f"expected {result['expected']}")
    if args.check:
        if growth > args.max_growth_mib:
            failures.append(f"RSS grew {growth:.1f} MiB > {args.max_growth_mib} MiB")
        if stall["cpu_s"] > args.max_stall_cpu_s:
            failures.append(f"server used {stall['cpu_s']:.3f} s CPU while the client stalled "
                            f"(> {args.max_stall_cpu_s} s): the solver ran ahead")
    for failure in failures:
        print("FAIL", failure)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
