"""A client that cancels or vanishes mid-stream: the server's workers stop computing
within 50 ms (the issue's bound).

The proof is the kernel's accounting of the worker threads' CPU time
(/proc/PID/task/TID/schedstat, nanoseconds), polled every 0.5 ms after the cancel:
the release time is when that time last grew. The workers are the threads that were
busy while the call ran; afterwards they must also be asleep (state S), waiting for
work, not spinning.
"""

import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time

import grpc
import pytest

from cpu_watch import busy_threads, cpu_ns, time_until_idle
from fault_support import HERE, KillableServer, pb, server_binary, stub, sweep_request

RELEASE_BOUND_S = 0.050  # the requirement, not a tuned value


@pytest.fixture()
def server(tmp_path):
    # The cache file goes to a tmpfs (/dev/shm) when there is one: a point that finishes
    # just as the cancel arrives is still stored, and on a disk shared with other work
    # a WAL checkpoint's fsync could stall that worker for longer than the bound, which
    # would measure the disk, not the server's reaction.
    cache_dir = tmp_path
    if os.path.isdir("/dev/shm") and os.access("/dev/shm", os.W_OK):
        cache_dir = tempfile.mkdtemp(prefix="gearrattle-cancel-", dir="/dev/shm")
    process = KillableServer(server_binary(), os.path.join(cache_dir, "c.sqlite"),
                             str(tmp_path / "server.log"), extra_args=["--workers", "2"])
    process.start()
    try:
        yield process
    finally:
        process.stop()
        if cache_dir != tmp_path:
            shutil.rmtree(cache_dir, ignore_errors=True)


def long_sweep():
    # Thousands of distinct points: minutes of work, far beyond the test.
    return sweep_request([0.3 + 1e-4 * k for k in range(20000)])


def long_simulation():
    # No samples, no events: the worker computes without ever waiting for the client.
    request = pb.SimulateRequest(model=pb.ModelSpec(), t_end_s=3000.0, sample_dt_s=0.0,
                                 omit_events=True)
    request.model.loading.forces.load_ratio = 0.5
    return request


def consume(call, outcome):
    try:
        for _ in call:
            pass
        outcome["code"] = grpc.StatusCode.OK
    except grpc.RpcError as error:
        outcome["code"] = error.code()


def measure_cancel(server, start_call):
    channel, gearrattle = stub(server.address)
    with channel:
        call = start_call(gearrattle)
        outcome = {}
        reader = threading.Thread(target=consume, args=(call, outcome))
        reader.start()
        workers = busy_threads(server.pid)
        assert workers, "no thread was computing: the call must be running before the cancel"
        before_ns = cpu_ns(server.pid, workers)
        cancelled_at = time.monotonic()
        call.cancel()
        release_s, states = time_until_idle(server.pid, workers, cancelled_at, before_ns)
        reader.join(timeout=10)
    return release_s, states, workers, outcome.get("code")


@pytest.mark.parametrize("kind", ["sweep", "simulate"])
def test_cancel_releases_the_workers_within_50_ms(server, kind):
    start = (lambda g: g.Sweep(long_sweep(), timeout=120)) if kind == "sweep" else (
        lambda g: g.Simulate(long_simulation(), timeout=120))
    release_s, states, workers, code = measure_cancel(server, start)
    print(f"{kind}: cancel released {len(workers)} worker(s) in {release_s * 1000:.1f} ms")
    assert code == grpc.StatusCode.CANCELLED
    assert release_s <= RELEASE_BOUND_S
    assert set(states.values()) == {"S"}, states


CLIENT = """
import sys
sys.path.insert(0, sys.argv[2])
from fault_support import stub, sweep_request
channel, gearrattle = stub(sys.argv[1])
for point in gearrattle.Sweep(sweep_request([0.3 + 1e-4 * k for k in range(20000)])):
    print("streaming", flush=True)
"""


def test_client_killed_mid_stream_releases_the_workers_within_50_ms(server):
    client = subprocess.Popen([sys.executable, "-c", CLIENT, server.address, HERE],
                              stdout=subprocess.PIPE, text=True)
    try:
        assert client.stdout.readline().strip() == "streaming"
        workers = busy_threads(server.pid)
        assert workers, "no thread was computing while the client streamed"
        before_ns = cpu_ns(server.pid, workers)
        killed_at = time.monotonic()
        client.kill()  # SIGKILL: the kernel closes its socket, nothing says goodbye
        client.wait()
        # The clock starts when the client is gone: the kernel closes a dying process's
        # sockets only after tearing down its memory, which on a loaded machine alone
        # can take tens of ms and is no part of the server's reaction. Any CPU the
        # workers used since before the kill still shows (before_ns).
        gone_at = time.monotonic()
        release_s, states = time_until_idle(server.pid, workers, gone_at, before_ns)
    finally:
        if client.poll() is None:
            client.kill()
        client.stdout.close()
    print(f"client SIGKILL released {len(workers)} worker(s) in {release_s * 1000:.1f} ms "
          f"after the client was gone ({(gone_at - killed_at) * 1000:.1f} ms after the kill)")
    assert release_s <= RELEASE_BOUND_S
    assert set(states.values()) == {"S"}, states
    assert "status=CANCELLED" in server.log_text()
