"""The replicated stack of docker/compose.yaml under podman-compose: Redis, three
gearrattle-server replicas and the HAProxy balancer, all from images built here, with
tests/container/compose.test.yaml's test settings (no memory LRU, one worker per
replica). The host's CLI reaches it through the balancer's one published port.

The checks of the host scale-out test (tests/scaleout/test_scaleout.py), now through a
real balancer in front of real containers: a sharded 600-point sweep equals one
server's; the same sweep again is served from Redis; every replica gets calls; a
replica killed mid-sweep loses no point; Redis restarted mid-sweep costs computing
time, not results, and the replicas use it again afterwards.
"""

import os
import signal
import subprocess
import sys
import tempfile
import threading
import time

import pytest

import podman
from results import SWEEP, SWEEP_POINTS, cache_hits, points
from stack import COMPOSE_FILE, REPO, TEST_SETTINGS, running_stack

sys.path.insert(0, os.path.join(REPO, "tests", "scaleout"))
from cluster import Replica  # noqa: E402


@pytest.fixture(scope="module")
def stack(cli, figures):
    started = time.monotonic()
    with running_stack(podman.PREFIX, [COMPOSE_FILE, TEST_SETTINGS], cli.binary) as up:
        figures["stack_up_to_balanced_s"] = round(time.monotonic() - started, 3)
        yield up


@pytest.fixture(scope="module")
def reference(cli, tmp_path_factory, figures):
    """The 600-point sweep of one host-built server without any cache, unsharded."""
    directory = tmp_path_factory.mktemp("stack-reference")
    with Replica("none", str(directory / "single.log")) as single:
        started = time.monotonic()
        result = cli(*SWEEP, server=single.address)
        figures["sweep600_one_host_server_s"] = round(time.monotonic() - started, 3)
    assert result.returncode == 0, result.stderr
    expected = points(result.stdout)
    assert [point["index"] for point in expected] == list(range(SWEEP_POINTS))
    return expected


def test_a_sharded_sweep_through_the_balancer_equals_one_servers(stack, cli, reference,
                                                                 figures):
    started = time.monotonic()
    result = cli(*SWEEP, "--shards", "3", server=stack.address)
    figures["sweep600_stack_3_shards_s"] = round(time.monotonic() - started, 3)
    assert result.returncode == 0, result.stderr
    assert points(result.stdout) == reference  # same values, same (index) order
    assert not any(cache_hits(result.stdout)), "Redis was empty: every point is computed"
    assert stack.redis_cli("DBSIZE") == str(SWEEP_POINTS)


def test_the_same_sweep_again_is_served_from_redis(stack, cli, reference):
    hits = stack.counts("gearrattle_cache_hits_total", tier="redis")
    misses = stack.counts("gearrattle_cache_misses_total", tier="redis")
    result = cli(*SWEEP, "--shards", "3", server=stack.address)
    assert result.returncode == 0, result.stderr
    assert points(result.stdout) == reference
    assert all(cache_hits(result.stdout))
    # No LRU on the replicas: one Redis hit per point, summed over the replicas.
    hits_after = stack.counts("gearrattle_cache_hits_total", tier="redis")
    misses_after = stack.counts("gearrattle_cache_misses_total", tier="redis")
    assert sum(hits_after.values()) - sum(hits.values()) == SWEEP_POINTS
    assert sum(misses_after.values()) == sum(misses.values())


def test_the_balancer_spreads_calls_over_every_replica(stack, cli):
    steady = stack.counts("gearrattle_requests_total", method="SteadyState", code="OK")
    sweeps = stack.counts("gearrattle_requests_total", method="Sweep", code="OK")
    calls = 9
    for number in range(calls):  # each a new CLI process, so a new client connection
        alpha = f"{0.41 + 0.01 * number:.2f}"
        assert cli("steady", "--load-ratio", alpha, "--json",
                   server=stack.address).returncode == 0
    # One connection, three streams at once: the balancer splits them per call.
    grid = ["sweep", "--param", "load_ratio", "--from", "0.6", "--to", "0.7", "--steps", "30",
            "--json", "--shards", "3"]
    assert cli(*grid, server=stack.address).returncode == 0
    steady_after = stack.counts("gearrattle_requests_total", method="SteadyState", code="OK")
    sweeps_after = stack.counts("gearrattle_requests_total", method="Sweep", code="OK")
    steady_delta = {r: steady_after[r] - steady[r] for r in stack.replicas}
    sweep_delta = {r: sweeps_after[r] - sweeps[r] for r in stack.replicas}
    assert sum(steady_delta.values()) == calls and sum(sweep_delta.values()) == 3
    assert all(steady_delta[r] >= 1 for r in stack.replicas), steady_delta
    assert all(sweep_delta[r] >= 1 for r in stack.replicas), sweep_delta


# The interruption tests' grid: the same range, three times as dense, so that the sweep
# (about 2 s on the stack) outlasts a `podman stop` and `start` of Redis in its middle.
LONG_POINTS = 3 * SWEEP_POINTS
LONG_SWEEP = [str(LONG_POINTS) if word == str(SWEEP_POINTS) else word for word in SWEEP]


@pytest.fixture(scope="module")
def long_reference(cli, tmp_path_factory):
    directory = tmp_path_factory.mktemp("stack-long-reference")
    with Replica("none", str(directory / "single.log")) as single:
        result = cli(*LONG_SWEEP, server=single.address)
    assert result.returncode == 0, result.stderr
    return points(result.stdout)


def interrupted_sweep(stack, cli, actions, timeout_s=180):
    """The sharded LONG_SWEEP through the balancer; actions: [(lines, action)], each
    action called once that many points are printed. Returns (exit code, stdout,
    stderr)."""
    command = [cli.binary, "--server", stack.address, *LONG_SWEEP, "--shards", "3"]
    environment = dict(os.environ)
    environment.pop("GEARRATTLE_SERVER", None)
    with tempfile.TemporaryFile(mode="w+") as errors:
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=errors, text=True,
                                   env=environment)
        watchdog = threading.Timer(timeout_s, process.kill)  # a hung sweep fails, not hangs
        watchdog.start()
        try:
            # Points print in index order, so N lines mean shard 0 is N points in, and
            # the other shards, started at the same moment, about as far into theirs.
            # Everything is read through the same buffered file: communicate() would
            # read the pipe beside it and lose what readline() had buffered already.
            lines = []
            for after_lines, action in actions:
                while len(lines) < after_lines:
                    line = process.stdout.readline()
                    assert line, f"the sweep ended after {len(lines)} points"
                    lines.append(line)
                action()
            lines.append(process.stdout.read())
            process.wait()
        finally:
            watchdog.cancel()
            if process.poll() is None:
                process.kill()
                process.wait()
        errors.seek(0)
        return process.returncode, "".join(lines), errors.read()


def test_a_replica_killed_mid_sweep_loses_no_point(stack, cli, long_reference):
    stack.redis_cli("FLUSHALL")  # computed again, so that the shards take a while
    victim = stack.replicas[1]
    restarts = podman.inspect(victim)["RestartCount"]
    # SIGKILL from the host to the container's PID 1, the server: a crash (as the OOM
    # killer would do it), without the delay of a `podman kill` round trip, so that it
    # lands while the shards are running.
    pid = podman.state(victim)["Pid"]
    code, stdout, errors = interrupted_sweep(
        stack, cli, [(20, lambda: os.kill(pid, signal.SIGKILL))])
    assert code == 0, errors
    assert points(stdout) == long_reference
    assert "a sweep shard failed" in errors, "the kill must hit a running shard"
    assert not all(cache_hits(stdout)), "Redis was flushed: points were computed again"
    # restart: unless-stopped brings the replica back, and the balancer sends it calls.
    podman.wait_healthy(victim, timeout_s=60)
    assert podman.inspect(victim)["RestartCount"] == restarts + 1
    stack.wait_until_balanced()


def test_redis_restarted_mid_sweep_degrades_to_computing_and_recovers(stack, cli,
                                                                      long_reference):
    stack.redis_cli("FLUSHALL")
    code, stdout, errors = interrupted_sweep(stack, cli, [
        (20, lambda: podman.podman("stop", "-t", "0", stack.redis)),
        (LONG_POINTS // 2, lambda: podman.podman("start", stack.redis))])
    assert code == 0, errors
    assert points(stdout) == long_reference  # computed while Redis was away: same results
    assert stack.redis_cli("PING") == "PONG"
    # The replicas reconnect after their backoff (at most 2 s) and store results again.
    deadline = time.monotonic() + 30
    while int(stack.redis_cli("DBSIZE")) == 0 and time.monotonic() < deadline:
        assert cli("steady", "--load-ratio", "0.777", "--json",
                   server=stack.address).returncode == 0
        time.sleep(0.3)
    assert int(stack.redis_cli("DBSIZE")) >= 1, "no replica stored a result in Redis again"
    logs = {replica: podman.logs(replica) for replica in stack.replicas}
    assert any("serving without it" in log for log in logs.values()), logs
    assert any("reachable again" in log for log in logs.values()), logs
