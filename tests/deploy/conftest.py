"""Fixtures of the deployment tests: the e2e tests' CLI runner, reused as it is."""

import importlib.util
import os

import pytest

_E2E = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "e2e")


def _load_e2e_fixtures():
    # Loaded under a name of its own: a second module called "conftest" would clash.
    spec = importlib.util.spec_from_file_location("e2e_fixtures",
                                                  os.path.join(_E2E, "conftest.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


_e2e = _load_e2e_fixtures()


@pytest.fixture(scope="session")
def cli():
    binary = _e2e.default_binary("gearrattle")
    if not os.access(binary, os.X_OK):
        pytest.fail(f"gearrattle CLI not found at {binary}; build it or set GEARRATTLE_CLI_BIN")
    return _e2e.Cli(binary)
