"""One gearrattle-server container, built from docker/Dockerfile, as a user would run it:

    podman run -d -p 127.0.0.1:PORT:50051 -v VOLUME:/var/cache/gearrattle IMAGE

It must run as its unprivileged user, become healthy through the image's own
HEALTHCHECK command, answer the host's CLI with the paper's six cases exactly as a
server built on the host does, keep its SQLite cache on the named volume across a
restart, drain and exit 0 on SIGTERM, and refuse bad flags with a clear message.
"""

import datetime
import re
import subprocess
import threading
import time
import types

import pytest

import podman
from results import PAPER_CASES, cache_hits, result, steady_arguments

IMAGE_USER = "10001:10001"  # docker/Dockerfile's USER, which docker/k8s repeats
# What docs/operations.md promises for a stop: the drain, then up to 2 s for cancelled
# calls to finish and 2 s for gRPC to close its connections (server/main.cc).
SHUTDOWN_GRACE_S = 4.0


@pytest.fixture(scope="module")
def cache_volume():
    volume = podman.create_volume("cache")
    yield volume
    podman.remove_volume(volume)


@pytest.fixture(scope="module")
def container(cache_volume, figures):
    port = podman.free_port()
    started = time.monotonic()
    name = podman.run_detached("single", podman.SERVER_IMAGE, options=[
        "-p", f"127.0.0.1:{port}:50051", "-v", f"{cache_volume}:/var/cache/gearrattle"])
    try:
        podman.wait_healthy(name)
        # From `podman run` (a new container on a new volume) to the first passing check.
        figures["single_container_start_to_healthy_s"] = round(time.monotonic() - started, 3)
        yield types.SimpleNamespace(name=name, address=f"127.0.0.1:{port}")
    finally:
        podman.remove_container(name)


def test_the_image_keeps_its_healthcheck_user_and_volume(figures):
    image = podman.image_inspect(podman.SERVER_IMAGE)
    # An OCI-format image drops HEALTHCHECK with only a warning: the script builds with
    # --format docker, and this says so if that ever changes.
    assert (image.get("Healthcheck") or {}).get("Test") == [
        "CMD", "gearrattle", "--server", "127.0.0.1:50051", "--timeout", "3", "health"], image
    assert image["Config"]["User"] == IMAGE_USER
    assert "/var/cache/gearrattle" in image["Config"]["Volumes"]
    figures["server_image_mb"] = round(image["Size"] / 1e6, 1)


def test_the_server_runs_as_the_unprivileged_user(container):
    status = podman.podman("exec", container.name, "cat", "/proc/1/status").stdout
    uids = next(line.split()[1:] for line in status.splitlines() if line.startswith("Uid:"))
    gids = next(line.split()[1:] for line in status.splitlines() if line.startswith("Gid:"))
    assert uids == ["10001"] * 4 and gids == ["10001"] * 4  # real, effective, saved, fs
    command = podman.podman("exec", container.name, "cat", "/proc/1/cmdline").stdout
    assert command.split("\0")[0] == "gearrattle-server"


def test_the_container_is_healthy_by_its_own_healthcheck(container):
    health = podman.state(container.name)["Health"]
    assert health["Status"] == "healthy", health


def test_the_paper_cases_equal_the_host_built_servers_bit_for_bit(container, host_server, cli):
    for alpha, damping in PAPER_CASES:
        ours = cli(*steady_arguments(alpha, damping), server=container.address)
        assert ours.returncode == 0, ours.stderr
        reference = cli(*steady_arguments(alpha, damping), server=host_server.address)
        assert reference.returncode == 0, reference.stderr
        assert result(ours.stdout) == result(reference.stdout), (alpha, damping)
        assert cache_hits(ours.stdout) == [False], "a new volume: every case is computed"


def test_the_cache_on_the_volume_survives_a_restart(container, cli, figures):
    before = {case: result(cli(*steady_arguments(*case), server=container.address).stdout)
              for case in PAPER_CASES}
    podman.podman("stop", "-t", "20", container.name, timeout_s=60)
    assert podman.state(container.name)["ExitCode"] == 0, podman.logs(container.name)
    started = time.monotonic()
    podman.podman("start", container.name)
    podman.wait_healthy(container.name)
    figures["single_container_restart_to_healthy_s"] = round(time.monotonic() - started, 3)
    for case in PAPER_CASES:
        again = cli(*steady_arguments(*case), server=container.address)
        assert again.returncode == 0, again.stderr
        assert cache_hits(again.stdout) == [True], f"{case} was computed again"
        assert result(again.stdout) == before[case]


def test_a_bad_flag_exits_non_zero_with_a_clear_message(server_container):
    for flags, message in [
        (["--no-such-flag"], "The following argument was not expected: --no-such-flag"),
        (["--workers", "0"], "--workers: must be > 0, got 0"),
        (["--cache", "bogus:x"], 'cache spec "bogus:x"'),
    ]:
        started = server_container(f"bad{flags[0].strip('-')}", *flags)
        exit_code = podman.wait_exited(started.name, timeout_s=30)
        assert exit_code != 0, flags
        assert message in podman.logs(started.name), (flags, podman.logs(started.name))


def engine_time(text):
    """An RFC 3339 UTC time as podman writes it (2026-12-17T04:01:02.123456789Z), as a
    Unix time."""
    whole, _, rest = text.partition(".")
    digits = "".join(ch for ch in rest if ch.isdigit())[:6] or "0"
    if not text.endswith("Z"):
        raise AssertionError(f"not a UTC time: {text}")
    moment = datetime.datetime.strptime(whole.rstrip("Z"), "%Y-%m-%dT%H:%M:%S")
    return moment.replace(tzinfo=datetime.timezone.utc).timestamp() + int(digits) / 10 ** len(digits)


def logged_at(container, text):
    """When the container's log got the first line containing text (podman's own
    timestamp of the line), as a Unix time."""
    logs = podman.podman("logs", "-t", container)  # the server's stderr comes as stderr
    for line in (logs.stdout + logs.stderr).splitlines():
        if text in line:
            return engine_time(line.split(" ", 1)[0])
    raise AssertionError(f"{text!r} not in the log of {container}:\n{podman.logs(container)}")


def server_stamped_at(container, text):
    """The server's own timestamp (spdlog's "[YYYY-mm-dd HH:MM:SS.mmm]", UTC in the
    container) of the first log line containing text, as a Unix time: unlike the engine's
    stamp, it does not move when the engine reads the log late on a loaded machine."""
    logs = podman.podman("logs", container)
    for line in (logs.stdout + logs.stderr).splitlines():
        if text in line:
            match = re.search(r"\[(\d{4}-\d\d-\d\d \d\d:\d\d:\d\d)\.(\d{3})\]", line)
            assert match, f"no server timestamp in {line!r}"
            moment = datetime.datetime.strptime(match.group(1), "%Y-%m-%d %H:%M:%S")
            return (moment.replace(tzinfo=datetime.timezone.utc).timestamp()
                    + int(match.group(2)) / 1000)
    raise AssertionError(f"{text!r} not in the log of {container}:\n{podman.logs(container)}")


def test_sigterm_drains_and_exits_0_within_the_drain_time(server_container, cli, figures):
    drain_s = 2.0
    started = server_container("drain", options=["-e", f"GEARRATTLE_DRAIN_SECONDS={drain_s}"])
    podman.wait_healthy(started.name)
    # A sweep far longer than the drain (tens of seconds of computing), in flight when
    # SIGTERM arrives: it is cancelled after the drain, and the server still exits 0.
    # Its output is read as it comes, as a client does (a client that stops reading
    # holds gRPC's shutdown up: docs/operations.md, "What running the containers
    # showed").
    sweep = subprocess.Popen(
        [cli.binary, "--server", started.address, "sweep", "--param", "load_ratio",
         "--from", "0.3", "--to", "1.05", "--steps", "40000", "--json"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    output = {}
    try:
        first = sweep.stdout.readline()
        assert first, "the sweep produced no point: " + sweep.stderr.read()
        reader = threading.Thread(
            target=lambda: output.update(zip(("out", "err"), sweep.communicate(timeout=60))))
        reader.start()
        podman.podman("kill", "--signal", "TERM", started.name)
        exit_code = podman.wait_exited(started.name, timeout_s=drain_s + 30)
        reader.join(timeout=60)
    finally:
        if sweep.poll() is None:
            sweep.kill()
            sweep.wait()
    log = podman.logs(started.name)
    assert exit_code == 0, log
    # From the server's receipt of SIGTERM (its log line) to the process's exit, both
    # on the engine's clock: what the server controls, without podman's own latency.
    received = logged_at(started.name, "received Terminated")
    stop_s = engine_time(podman.state(started.name)["FinishedAt"]) - received
    figures["sigterm_to_exit_s"] = round(stop_s, 3)
    # The drain itself on the server's clock: the engine stamps a line when it reads it,
    # which on a loaded machine came 26 ms late for the first line and not for the
    # second (a CI run measured 1.974 s between the engine's stamps). 1 ms: the stamps'
    # resolution.
    drained_s = (server_stamped_at(started.name, "cancelling them")
                 - server_stamped_at(started.name, "received Terminated"))
    assert drained_s >= drain_s - 0.001, ("cancelled before the drain ended", drained_s)
    assert stop_s <= drain_s + SHUTDOWN_GRACE_S, (stop_s, log)
    assert f"draining for up to {drain_s:g} s" in log, log
    assert "rpc=Sweep" in log and "status=CANCELLED" in log, log
    assert sweep.returncode != 0 and "CANCELLED" in output.get("err", ""), output.get("err")
