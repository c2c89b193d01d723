"""Fixtures of the end-to-end tests: the real CLI against a real server process."""

import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from server_process import ServerProcess, default_binary  # noqa: E402


class Cli:
    """Runs the gearrattle binary; returns CompletedProcess with text stdout/stderr."""

    def __init__(self, binary):
        self.binary = binary

    def __call__(self, *args, server=None, timeout_s=120):
        command = [self.binary]
        if server is not None:
            command += ["--server", server]
        command += [str(arg) for arg in args]
        environment = dict(os.environ)
        environment.pop("GEARRATTLE_SERVER", None)  # only --server decides, never the caller's env
        return subprocess.run(command, capture_output=True, text=True, timeout=timeout_s,
                              env=environment)


@pytest.fixture(scope="session")
def cli():
    binary = default_binary("gearrattle")
    if not os.access(binary, os.X_OK):
        pytest.fail(f"gearrattle CLI not found at {binary}; build it or set GEARRATTLE_CLI_BIN")
    return Cli(binary)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    binary = default_binary("gearrattle-server")
    if not os.access(binary, os.X_OK):
        pytest.fail(f"gearrattle-server not found at {binary}; build it or set "
                    f"GEARRATTLE_SERVER_BIN")
    directory = tmp_path_factory.mktemp("server")
    process = ServerProcess(binary, str(directory / "c.sqlite"), str(directory / "server.log"))
    process.start()
    try:
        yield process
    finally:
        process.stop()
