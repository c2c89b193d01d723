"""podman, driven from the container tests: containers, volumes and their clean-up.

Every container and volume a test makes is named PREFIX-... and labelled
org.gearrattle.container-tests=PREFIX, where PREFIX ($GEARRATTLE_CT_PREFIX, set by
scripts/run-container-tests.sh) is unique to one run: the fixtures remove what they
made, and the script's trap removes whatever carries the label, so a run never touches
another run's containers, or anybody else's.
"""

import json
import os
import re
import socket
import subprocess
import time

PREFIX = os.environ.get("GEARRATTLE_CT_PREFIX") or f"grct-manual-{os.getpid()}"
LABEL = "org.gearrattle.container-tests"
SERVER_IMAGE = os.environ.get("GEARRATTLE_SERVER_IMAGE", "localhost/gearrattle-server:latest")


def podman(*arguments, check=True, timeout_s=120):
    """Runs `podman ARGUMENTS`; CompletedProcess with text output. check: a non-zero exit
    fails the test with podman's own message."""
    result = subprocess.run(["podman", *map(str, arguments)], capture_output=True, text=True,
                            timeout=timeout_s)
    if check and result.returncode != 0:
        raise AssertionError(f"podman {' '.join(map(str, arguments))} exited "
                             f"{result.returncode}: {result.stderr.strip()}")
    return result


def name(suffix):
    return f"{PREFIX}-{suffix}"


def free_port():
    """A port of 127.0.0.1 nobody listens on now (bound by the kernel, then released)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def create_volume(suffix):
    volume = name(suffix)
    podman("volume", "create", "--label", f"{LABEL}={PREFIX}", volume)
    return volume


def remove_volume(volume):
    podman("volume", "rm", "-f", volume, check=False)


def run_detached(suffix, image, *command, options=()):
    """`podman run -d` of IMAGE [COMMAND...] as PREFIX-SUFFIX; returns the name."""
    container = name(suffix)
    podman("run", "-d", "--name", container, "--label", f"{LABEL}={PREFIX}", *options,
           image, *command)
    return container


def remove_container(container, stop_timeout_s=20):
    # -v: also the anonymous volume the image's VOLUME gives a container started without
    # one of its own (podman rm keeps it otherwise).
    podman("rm", "-f", "-v", "-t", stop_timeout_s, container, check=False, timeout_s=60)


def inspect(container):
    return json.loads(podman("inspect", "--type", "container", container).stdout)[0]


def image_inspect(image):
    return json.loads(podman("image", "inspect", image).stdout)[0]


def state(container):
    return inspect(container)["State"]


def logs(container):
    result = podman("logs", container, check=False)
    return result.stdout + result.stderr


def wait_exited(container, timeout_s):
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        current = state(container)
        if current["Status"] in ("exited", "stopped"):
            return current["ExitCode"]
        time.sleep(0.1)
    raise AssertionError(f"{container} still running after {timeout_s} s; log:\n"
                         f"{logs(container)}")


def wait_healthy(container, timeout_s=60):
    """Runs the image's HEALTHCHECK command until it passes; returns the seconds it took.

    Podman schedules health checks with systemd timers, and these machines run no
    systemd, so nothing would run them: `podman healthcheck run` runs the configured
    command once and records the result in the container's health status, as the timer
    would. Every 0.1 s here, so that the time measured is the server's, not the
    schedule's."""
    started = time.monotonic()
    deadline = started + timeout_s
    while time.monotonic() < deadline:
        if podman("healthcheck", "run", container, check=False).returncode == 0:
            return time.monotonic() - started
        if state(container)["Status"] != "running":
            raise AssertionError(f"{container} stopped before it became healthy; log:\n"
                                 f"{logs(container)}")
        time.sleep(0.1)
    raise AssertionError(f"{container} not healthy after {timeout_s} s; log:\n{logs(container)}")


def http_get_inside(container, port, path):
    """The body of GET http://127.0.0.1:PORT/PATH as seen inside the container.

    The server image has no HTTP client, but it has bash, whose /dev/tcp opens the
    connection in the container's own network namespace: nothing is published, and no
    address of the container network is contacted from the host."""
    script = (f'exec 3<>/dev/tcp/127.0.0.1/{int(port)} && '
              f'printf "GET {path} HTTP/1.0\\r\\nHost: 127.0.0.1\\r\\n\\r\\n" >&3 && cat <&3')
    response = podman("exec", container, "bash", "-c", script, timeout_s=30).stdout
    head, _, body = response.partition("\n\n")  # text mode: CRLF arrives as \n
    assert re.match(r"HTTP/1\.[01] 200 ", head), f"GET {path} in {container}: {head!r}"
    return body
