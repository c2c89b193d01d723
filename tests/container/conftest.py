"""Fixtures of the container tests (scripts/run-container-tests.sh runs them).

The images are built by the script before pytest starts; the host-built binaries
(build/release/bin, or $GEARRATTLE_CLI_BIN and $GEARRATTLE_SERVER_BIN) are the CLI the
tests drive and the reference server the containers' results must equal.
"""

import importlib.util
import json
import os
import sys
import types

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(REPO, "tests", "e2e"))
import podman  # noqa: E402
from server_process import ServerProcess, default_binary  # noqa: E402


def _e2e_fixtures():
    # The e2e tests' CLI runner, loaded under a name of its own (a second module called
    # "conftest" would clash with this one).
    spec = importlib.util.spec_from_file_location(
        "e2e_fixtures", os.path.join(REPO, "tests", "e2e", "conftest.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


Cli = _e2e_fixtures().Cli


@pytest.fixture(scope="session")
def cli():
    binary = default_binary("gearrattle")
    if not os.access(binary, os.X_OK):
        pytest.fail(f"gearrattle CLI not found at {binary}; build it or set GEARRATTLE_CLI_BIN")
    return Cli(binary)


@pytest.fixture(scope="session")
def host_server(tmp_path_factory):
    """A gearrattle-server built on the host, with a cache of its own: the reference."""
    binary = default_binary("gearrattle-server")
    if not os.access(binary, os.X_OK):
        pytest.fail(f"gearrattle-server not found at {binary}; build it or set "
                    f"GEARRATTLE_SERVER_BIN")
    directory = tmp_path_factory.mktemp("host-server")
    process = ServerProcess(binary, str(directory / "c.sqlite"), str(directory / "server.log"))
    process.start()
    try:
        yield process
    finally:
        process.stop()


@pytest.fixture(scope="session")
def figures():
    """Measured figures, written as JSON to $GEARRATTLE_CT_FIGURES at the end (the script
    prints them; docs/operations.md quotes them)."""
    collected = {}
    yield collected
    path = os.environ.get("GEARRATTLE_CT_FIGURES")
    if path:
        with open(path, "w", encoding="utf-8") as f:
            json.dump(collected, f, indent=2, sort_keys=True)
            f.write("\n")


@pytest.fixture
def server_container():
    """start(suffix, *command, options=()) runs the server image detached with its gRPC
    port published on a free port of 127.0.0.1; every container started is removed at
    the end of the test."""
    started = []

    def start(suffix, *command, options=()):
        port = podman.free_port()
        container = podman.run_detached(suffix, podman.SERVER_IMAGE, *command, options=[
            "-p", f"127.0.0.1:{port}:50051", *options])
        started.append(container)
        return types.SimpleNamespace(name=container, address=f"127.0.0.1:{port}")

    yield start
    for container in started:
        podman.remove_container(container)
