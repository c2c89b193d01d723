"""SIGTERM while sweeps stream: each stream ends with a clear status (OK when it finished
within --drain-seconds, CANCELLED saying how far it got when it did not), and the
process exits 0 within its drain deadline plus the documented grace (main.cc: 2 s for
cancelled calls to finish and 2 s for gRPC to close connections)."""

import re
import signal
import threading
import time

import grpc

from fault_support import KillableServer, server_binary, stub, sweep_request

SHUTDOWN_GRACE_S = 4.0  # kShutdownGrace twice in server/main.cc (cancelled calls, then gRPC)


def stream_points(address, values, outcome, started):
    channel, gearrattle = stub(address)
    with channel:
        points = 0
        try:
            for _ in gearrattle.Sweep(sweep_request(values), timeout=120):
                points += 1
                started.set()
            outcome["code"] = grpc.StatusCode.OK
        except grpc.RpcError as error:
            outcome["code"] = error.code()
            outcome["details"] = error.details()
        outcome["points"] = points
        started.set()


def run_and_terminate(tmp_path, drain_s, values):
    server = KillableServer(server_binary(), str(tmp_path / "c.sqlite"),
                            str(tmp_path / "server.log"),
                            extra_args=["--workers", "2", "--drain-seconds", str(drain_s)])
    server.start()
    try:
        outcome, started = {}, threading.Event()
        reader = threading.Thread(target=stream_points,
                                  args=(server.address, values, outcome, started))
        reader.start()
        assert started.wait(30), "the sweep never streamed a point"
        process = server.process
        signalled_at = time.monotonic()
        process.send_signal(signal.SIGTERM)
        code = process.wait(timeout=drain_s + SHUTDOWN_GRACE_S + 10)
        exit_s = time.monotonic() - signalled_at
        reader.join(timeout=10)
    finally:
        server.stop()
    return outcome, code, exit_s, server.log_text()


def test_sigterm_cancels_a_sweep_that_outlasts_the_drain_and_exits_0(tmp_path):
    drain_s = 1.0
    values = [0.3 + 1e-4 * k for k in range(20000)]  # minutes of work
    outcome, code, exit_s, log = run_and_terminate(tmp_path, drain_s, values)
    print(f"long sweep: {outcome}, exit {code} after {exit_s:.2f} s")
    assert code == 0
    assert exit_s <= drain_s + SHUTDOWN_GRACE_S
    assert exit_s >= drain_s  # it did wait for the drain before cancelling
    assert outcome["code"] == grpc.StatusCode.CANCELLED
    assert 0 < outcome["points"] < len(values)
    assert "calls still running after" in log and "status=CANCELLED" in log
    # The log says how far it got: at least what reached the client (a point may have
    # been finished but not yet sent when the stream was cancelled).
    finished = re.search(r"rpc=Sweep .*status=CANCELLED points=(\d+)/(\d+)", log)
    assert finished and int(finished.group(2)) == len(values)
    assert outcome["points"] <= int(finished.group(1)) < len(values)


def test_sigterm_lets_a_sweep_that_fits_the_drain_finish_and_exits_0(tmp_path):
    drain_s = 30.0
    values = [0.3 + 1e-3 * k for k in range(150)]  # well under a second of work
    outcome, code, exit_s, log = run_and_terminate(tmp_path, drain_s, values)
    print(f"short sweep: {outcome}, exit {code} after {exit_s:.2f} s")
    assert code == 0
    assert outcome == {"code": grpc.StatusCode.OK, "points": len(values)}
    assert exit_s < drain_s  # it exits as soon as the stream is done, not at the deadline
    assert "calls still running after" not in log
