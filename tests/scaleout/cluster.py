"""Real processes on 127.0.0.1 for the scale-out tests: one redis-server and several
gearrattle-server replicas sharing it.

Every child is tied to this process with PR_SET_PDEATHSIG (see tests/e2e/server_process.py),
so even a test runner killed by a timeout leaves no Redis or replica behind; stop() is
the normal way out and every fixture calls it.
"""

import os
import signal
import socket
import subprocess
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "e2e"))
from server_process import ServerProcess, default_binary, tied_to_parent  # noqa: E402


def free_port():
    """A port nobody listens on now (bound by the kernel, then released)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def redis_command(port, *arguments, timeout_s=5.0):
    """One command in the Redis protocol (RESP); returns the raw reply bytes."""
    request = f"*{len(arguments)}\r\n".encode()
    for argument in arguments:
        data = argument if isinstance(argument, bytes) else str(argument).encode()
        request += b"$%d\r\n%s\r\n" % (len(data), data)
    with socket.create_connection(("127.0.0.1", port), timeout=timeout_s) as connection:
        connection.sendall(request)
        connection.shutdown(socket.SHUT_WR)
        reply = b""
        while chunk := connection.recv(65536):
            reply += chunk
    return reply


def redis_binary():
    for candidate in (os.environ.get("GEARRATTLE_REDIS_SERVER"), "/usr/bin/redis-server",
                      "/usr/local/bin/redis-server"):
        if candidate and os.access(candidate, os.X_OK):
            return candidate
    raise RuntimeError("redis-server not found: install it (scripts/install-deps.sh) or set "
                       "GEARRATTLE_REDIS_SERVER")


class RedisProcess:
    """An empty, memory-only Redis on a free port of 127.0.0.1."""

    def __init__(self, log_path):
        self.port = free_port()
        self.log_path = log_path
        self._process = None

    @property
    def spec(self):
        return f"redis://127.0.0.1:{self.port}"

    def start(self, timeout_s=10.0):
        command = [redis_binary(), "--port", str(self.port), "--bind", "127.0.0.1",
                   "--save", "", "--appendonly", "no", "--daemonize", "no"]
        with open(self.log_path, "a", encoding="utf-8") as log:
            self._process = subprocess.Popen(tied_to_parent(command), stdout=log,
                                             stderr=subprocess.STDOUT)
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            try:
                if redis_command(self.port, "PING").startswith(b"+PONG"):
                    return
            except OSError:
                pass
            if self._process.poll() is not None:
                break
            time.sleep(0.02)
        self.stop()
        raise RuntimeError(f"redis-server did not answer on port {self.port}; "
                           f"log in {self.log_path}")

    def key_count(self):
        return int(redis_command(self.port, "DBSIZE")[1:].strip())

    def flush(self):
        assert redis_command(self.port, "FLUSHALL").startswith(b"+OK")

    def stop(self):
        process, self._process = self._process, None
        if process is not None and process.poll() is None:
            process.terminate()
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()


class Replica(ServerProcess):
    """One gearrattle-server on a port of its own, with the given cache spec and flags."""

    def __init__(self, cache_spec, log_path, extra_args=()):
        super().__init__(default_binary("gearrattle-server"), None, log_path, extra_args)
        self.cache_spec = cache_spec

    def command(self):
        return [self.binary, "--listen", "127.0.0.1:0", "--cache", self.cache_spec,
                *self.extra_args]

    def kill(self):
        """SIGKILL: no drain, its connections simply break (a crashed replica)."""
        process = self._process
        if process is not None and process.poll() is None:
            process.send_signal(signal.SIGKILL)
            process.wait()

    def running(self):
        return self._process is not None and self._process.poll() is None

    def log_text(self):
        with open(self.log_path, encoding="utf-8") as log:
            return log.read()


def ipv4_target(replicas):
    """gRPC's target for several static addresses: ipv4:A:P,B:Q,..."""
    return "ipv4:" + ",".join(replica.address for replica in replicas)
