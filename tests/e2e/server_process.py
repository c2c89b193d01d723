"""Start and stop a real gearrattle-server for the end-to-end tests.

The server listens on 127.0.0.1 port 0 (the kernel picks a free port, so parallel test
runs never collide) and reports the port in its "listening on HOST:PORT" line, which is
waited for. The child is tied to this process with PR_SET_PDEATHSIG, so even a test
runner killed by a timeout leaves no server behind; stop() is still the normal way out.

The tie is made by util-linux's setpriv, which sets it and execs the server (same pid),
not by a Popen preexec_fn: once gRPC's threads exist in the test process, a forked child
that runs Python before exec can block on a lock another thread held at the fork, and
Popen then waits for ever (seen about once in six runs of the SIGKILL fault test).
"""

import os
import queue
import re
import shutil
import signal
import subprocess
import threading
import time

_LISTENING = re.compile(r"listening on (\S+:\d+)")


def tied_to_parent(command):
    """command prefixed so that the server gets SIGTERM when this process dies."""
    setpriv = shutil.which("setpriv")
    if setpriv is None:
        return list(command)  # no tie: stop() and the fixtures' finalizers still clean up
    return [setpriv, "--pdeathsig", "TERM", "--", *command]


class ServerProcess:
    def __init__(self, binary, cache_path, log_path, extra_args=()):
        self.binary = binary
        self.cache_path = cache_path
        self.log_path = log_path
        self.extra_args = list(extra_args)
        self.address = None
        self._process = None
        self._drain = None

    def command(self):
        """The server's command line (the scale-out tests give it another cache)."""
        return [self.binary, "--listen", "127.0.0.1:0", "--cache", f"sqlite:{self.cache_path}",
                *self.extra_args]

    def start(self, timeout_s=30.0):
        command = self.command()
        log = open(self.log_path, "a", encoding="utf-8")
        log.write(f"$ {' '.join(command)}\n")
        log.flush()
        self._process = subprocess.Popen(tied_to_parent(command), stdout=subprocess.PIPE,
                                         stderr=subprocess.STDOUT, text=True)
        lines = queue.Queue()

        # Keeps reading after the listening line so that a chatty server never blocks on
        # a full pipe; everything lands in the log file for post-mortems.
        def drain(stream=self._process.stdout):
            for line in stream:
                log.write(line)
                log.flush()
                lines.put(line)
            log.close()
            lines.put(None)

        self._drain = threading.Thread(target=drain, daemon=True)
        self._drain.start()
        deadline = time.monotonic() + timeout_s
        while True:
            remaining = deadline - time.monotonic()
            try:
                line = lines.get(timeout=max(remaining, 0.01))
            except queue.Empty:
                line = ""
            if line is None or remaining <= 0:
                self.stop()
                raise RuntimeError(f"gearrattle-server did not report 'listening' within "
                                   f"{timeout_s} s; log in {self.log_path}")
            match = _LISTENING.search(line)
            if match:
                self.address = match.group(1)
                return self.address

    def stop(self, timeout_s=15.0):
        process, self._process = self._process, None
        if process is None:
            return
        if process.poll() is None:
            process.send_signal(signal.SIGTERM)  # graceful: drain, then exit
            try:
                process.wait(timeout=timeout_s)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait()
        if self._drain is not None:
            self._drain.join(timeout=5)

    def restart(self):
        self.stop()
        return self.start()

    def __enter__(self):
        self.start()
        return self

    def __exit__(self, *exc_info):
        self.stop()


def default_binary(name):
    """build/release/bin/<name> unless the environment (set by CTest) says otherwise."""
    variable = {"gearrattle": "GEARRATTLE_CLI_BIN",
                "gearrattle-server": "GEARRATTLE_SERVER_BIN"}[name]
    here = os.path.dirname(os.path.abspath(__file__))
    fallback = os.path.join(here, "..", "..", "build", "release", "bin", name)
    return os.environ.get(variable) or os.path.normpath(fallback)


def required_server_address(what):
    """$GEARRATTLE_SERVER for a test module that needs a running server: the module skips
    without it, unless GEARRATTLE_E2E_REQUIRE_SERVER=1 (run_with_server.py under CTest),
    where a missing server is a failure, never a silent skip."""
    import pytest

    address = os.environ.get("GEARRATTLE_SERVER")
    if not address:
        if os.environ.get("GEARRATTLE_E2E_REQUIRE_SERVER") == "1":
            raise RuntimeError("GEARRATTLE_SERVER is not set but a server is required")
        pytest.skip(f"GEARRATTLE_SERVER is not set: no server to {what}",
                    allow_module_level=True)
    return address
