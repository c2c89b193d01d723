"""A client in a third language against the server container: examples/node/demo.js
(@grpc/grpc-js and @grpc/proto-loader, proto/ loaded at run time), whose numbers must
be the CLI's for the same calls to the same container.

scripts/run-container-tests.sh installs the example's packages (npm ci) first.
"""

import json
import os
import shutil
import subprocess

import pytest

import podman
from conftest import REPO

EXAMPLE = os.path.join(REPO, "examples", "node")


@pytest.fixture(scope="module")
def demo_lines(tmp_path_factory):
    node = shutil.which("node")
    if node is None or not os.path.isdir(os.path.join(EXAMPLE, "node_modules")):
        pytest.fail("needs node and examples/node/node_modules (npm ci in examples/node)")
    port = podman.free_port()
    container = podman.run_detached("node", podman.SERVER_IMAGE,
                                    options=["-p", f"127.0.0.1:{port}:50051"])
    try:
        podman.wait_healthy(container)
        address = f"127.0.0.1:{port}"
        run = subprocess.run([node, "demo.js", "--server", address], cwd=EXAMPLE,
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, run.stdout + run.stderr
        lines = {line["call"]: line for line in map(json.loads, run.stdout.splitlines())}
        yield lines, address
    finally:
        podman.remove_container(container)


def cli_json(cli, address, *arguments):
    result = cli(*arguments, "--json", server=address)
    assert result.returncode == 0, result.stderr
    return [json.loads(line) for line in result.stdout.splitlines()]


def test_the_demo_makes_its_four_calls(demo_lines):
    lines, _ = demo_lines
    assert list(lines) == ["steady", "simulate", "sweep", "invalid"]


def test_its_steady_state_is_the_clis(demo_lines, cli):
    lines, address = demo_lines
    (expected,) = cli_json(cli, address, "steady", "--load-ratio", "0.5", "--damping", "linear")
    steady = lines["steady"]
    assert steady["outcome"] == "STEADY_OUTCOME_CONVERGED"
    assert steady["status"] == "IMPACT_STATUS_" + expected["status"].upper()
    for key in ("multiplicity", "x_max_m", "x_min_m", "a_rms_m_s2", "floquet_multipliers",
                "stable"):
        assert steady[key] == expected[key], key  # doubles through JSON: bit for bit


def test_its_streamed_simulation_arrives_whole(demo_lines):
    simulate = demo_lines[0]["simulate"]
    # 0.05 s sampled every 1 ms, both ends included: 51 samples.
    assert simulate["expected_samples"] == 51
    assert simulate["samples"] == simulate["summary_samples"] == 51
    assert simulate["chunks"] >= 1 and simulate["outcome"] == "RUN_OUTCOME_COMPLETED"


def test_its_sweep_is_the_clis(demo_lines, cli):
    lines, address = demo_lines
    # The same three values as an evenly spaced grid, with the CLI's stable flags.
    expected = cli_json(cli, address, "sweep", "--param", "load_ratio",
                        "--from", "0.5", "--to", "2", "--steps", "3")
    got = lines["sweep"]["points"]
    assert [p["index"] for p in got] == [p["index"] for p in expected] == [0, 1, 2]
    for ours, theirs in zip(got, expected):
        assert ours["valid"] and theirs["valid"]
        assert ours["value"] == theirs["value"]
        assert ours["x_max_m"] == theirs["x_max_m"]
        assert ours["status"] == "IMPACT_STATUS_" + theirs["status"].upper()


def test_an_invalid_request_comes_back_with_its_field_violation(demo_lines):
    invalid = demo_lines[0]["invalid"]
    assert invalid["code"] == "INVALID_ARGUMENT"
    fields = [violation["field"] for violation in invalid["violations"]]
    assert fields == ["model.gear_pair.damping_ratio"], invalid
    assert "-0.1" in invalid["violations"][0]["description"]
