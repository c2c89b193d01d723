"""The Compose stack of docker/compose.yaml under podman-compose, for the container tests
and tests/container/measure_stack_sweep.py: up, the containers of each service, their
metrics, down.
"""

import contextlib
import os
import subprocess
import sys
import time

import podman

REPO = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
COMPOSE_FILE = os.path.join(REPO, "docker", "compose.yaml")
TEST_SETTINGS = os.path.join(REPO, "tests", "container", "compose.test.yaml")
REPLICAS = 3  # deploy.replicas of compose.yaml's server service
METRICS_PORT = 9090  # the replicas' --metrics-listen

sys.path.insert(0, os.path.join(REPO, "tests", "e2e"))
from metrics_scrape import parse, value  # noqa: E402


class Stack:
    def __init__(self, project, files, cli_binary):
        self.project = project  # podman-compose names everything PROJECT_... and labels it
        self.files = list(files)
        self.cli_binary = cli_binary
        self.port = podman.free_port()
        self.address = f"127.0.0.1:{self.port}"
        self.replicas, self.redis, self.balancer = [], None, None

    def compose(self, *arguments, timeout_s=600):
        files = [argument for path in self.files for argument in ("-f", path)]
        environment = dict(os.environ, GEARRATTLE_PORT=str(self.port))
        result = subprocess.run(["podman-compose", "-p", self.project, *files, *arguments],
                                capture_output=True, text=True, env=environment, cwd=REPO,
                                timeout=timeout_s)
        assert result.returncode == 0, (
            f"podman-compose {' '.join(arguments)} exited {result.returncode}:\n"
            f"{result.stdout}\n{result.stderr}")
        return result

    def service_containers(self, service):
        return sorted(podman.podman(
            "ps", "-a", "--format", "{{.Names}}",
            "--filter", f"label=io.podman.compose.project={self.project}",
            "--filter", f"label=com.docker.compose.service={service}").stdout.split())

    def up(self):
        self.compose("up", "-d")
        self.replicas = self.service_containers("server")
        assert len(self.replicas) == REPLICAS, self.replicas
        for replica in self.replicas:
            podman.wait_healthy(replica)
        (self.redis,) = self.service_containers("redis")
        (self.balancer,) = self.service_containers("balancer")
        self.wait_until_balanced()

    def down(self):
        # podman-compose's down ignores stop_grace_period (1 s by default): give the
        # replicas their drain. It leaves the project's network behind (1.0.3).
        self.compose("down", "-t", "20")
        for network in podman.podman(
                "network", "ls", "-q", "--filter",
                f"label=io.podman.compose.project={self.project}").stdout.split():
            podman.podman("network", "rm", "-f", network)

    def cli(self, *arguments, timeout_s=120):
        return subprocess.run([self.cli_binary, "--server", self.address, *map(str, arguments)],
                              capture_output=True, text=True, timeout=timeout_s)

    def counts(self, name, **labels):
        """{replica: the value of one series in its /metrics}."""
        return {replica: value(parse(podman.http_get_inside(replica, METRICS_PORT, "/metrics")),
                               name, **labels)
                for replica in self.replicas}

    def wait_until_balanced(self, timeout_s=60):
        """Until every replica has been sent a call by the balancer (HAProxy finds the
        replicas through DNS and checks them before it sends them calls)."""
        series = ("gearrattle_requests_total", {"method": "Describe", "code": "OK"})
        before = self.counts(series[0], **series[1])
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            described = self.cli("describe", timeout_s=30)
            assert described.returncode == 0, described.stderr
            now = self.counts(series[0], **series[1])
            if all(now[replica] > before[replica] for replica in self.replicas):
                return
            time.sleep(0.2)
        raise AssertionError(f"the balancer did not reach every replica in {timeout_s} s:\n"
                             + podman.logs(self.balancer))

    def redis_cli(self, *arguments):
        return podman.podman("exec", self.redis, "redis-cli", *arguments).stdout.strip()


@contextlib.contextmanager
def running_stack(project, files, cli_binary):
    stack = Stack(project, files, cli_binary)
    try:
        stack.up()
        yield stack
    finally:
        stack.down()
