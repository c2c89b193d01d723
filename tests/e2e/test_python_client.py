"""The Python package `gearrattle` against a running server: $GEARRATTLE_SERVER is its
address, PYTHONPATH holds <build>/python (the generated stubs) and client/python.

Outside CTest the module skips when $GEARRATTLE_SERVER is unset. CTest runs it through
run_with_server.py, which starts a server and sets GEARRATTLE_E2E_REQUIRE_SERVER=1: a
missing server is then a failure, never a silent skip. The CLI comparisons use
$GEARRATTLE_CLI_BIN (set by CTest; default build/release/bin/gearrattle).
"""

import csv
import io
import json
import os
import shutil
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from server_process import default_binary, required_server_address  # noqa: E402

ADDRESS = required_server_address("test the Python client against")

import numpy as np  # noqa: E402

import gearrattle  # noqa: E402

REPOSITORY = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
PLOT_SCRIPT = os.path.join(REPOSITORY, "client", "python", "plot_orbit.py")
CSV_COLUMNS = ["t_s", "x_m", "v_m_s", "a_m_s2", "damping_force_n", "stiffness_force_n",
               "region"]
# Inputs off the defaults on purpose, micrometre flags included: the same bits must reach
# the server from either client (the CLI divides by 1e6, and so does the Python client).
CLI_FLAGS = ["--load-ratio", "0.7", "--damping", "linear", "--half-backlash-um", "45",
             "--x0-um", "3", "--v0", "0.01", "--mesh-stiffness", "1.2e8"]
PYTHON_INPUTS = {"load_ratio": 0.7, "damping": "linear", "half_backlash_um": 45, "x0_um": 3,
                 "v0": 0.01, "mesh_stiffness": 1.2e8}


def run_cli(*args):
    command = [default_binary("gearrattle"), "--server", ADDRESS, *[str(a) for a in args]]
    completed = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert completed.returncode == 0, completed.stderr
    return completed.stdout


@pytest.fixture(scope="module")
def client():
    with gearrattle.Client(ADDRESS) as connection:
        yield connection


def test_health_reports_serving_for_the_server_and_the_service(client):
    assert client.health() == "SERVING"
    assert client.health("gearrattle.v1.GearRattle") == "SERVING"


def test_describe_gives_the_same_defaults_and_limits_as_the_cli(client):
    described = client.describe()
    cli = json.loads(run_cli("describe", "--json"))
    assert described["defaults"] == cli["defaults"]
    assert described["sweep_parameters"] == cli["sweep_parameters"]
    for name, value in cli["limits"].items():
        assert described["limits"][name] == value


def test_steady_has_every_key_and_value_of_the_cli_json(client):
    ours = client.steady(**PYTHON_INPUTS)
    theirs = json.loads(run_cli("steady", "--json", *CLI_FLAGS))
    missing = set(theirs) - set(ours)
    assert not missing, f"keys of steady --json the client lacks: {sorted(missing)}"
    for key, value in theirs.items():
        if key in ("wall_time_s", "cache_hit"):
            continue  # a property of the call (second call: a cache hit), not of the orbit
        mine = ours[key]
        if isinstance(mine, np.ndarray):
            mine = mine.tolist()
        # Exact equality: both clients print or keep the server's doubles unchanged.
        assert mine == value, key
    assert ours["status"] == "double_sided" and ours["converged"] is True


def test_steady_params_round_trip_as_keyword_arguments(client):
    first = client.steady(**PYTHON_INPUTS)
    again = client.steady(**first["params"])
    assert again["cache_key"] == first["cache_key"]
    assert again["cache_hit"] is True


def test_steady_orbit_and_envelopes_come_as_numpy_arrays(client):
    result = client.steady(include_orbit=True, samples_per_period=1024, max_multiplicity=4,
                           load_ratio=0.5)
    orbit = result["orbit"]
    assert list(orbit) == CSV_COLUMNS
    assert all(isinstance(column, np.ndarray) for column in orbit.values())
    assert orbit["t_s"].shape == (result["multiplicity"] * 1024 + 1,)
    assert orbit["t_s"][-1] == pytest.approx(result["orbit_duration_s"], rel=1e-12)
    # The exact extremes bound the samples (sampling can only miss the peak).
    assert orbit["x_m"].max() <= result["x_max_m"]
    assert orbit["x_m"].min() >= result["x_min_m"]
    envelope = result["x_envelope"]
    assert envelope["value"].max() == result["x_max_m"]
    assert np.all(np.diff(envelope["t_s"]) >= 0)
    assert result["orbit_events"][0]["transition"] in ("enter", "leave")


def test_simulate_arrays_equal_the_cli_csv_bit_for_bit(client, tmp_path):
    events_path = tmp_path / "events.csv"
    text = run_cli("simulate", "--t-end", "0.03", "--sample-dt", "1e-5", "--events",
                   events_path, *CLI_FLAGS)
    rows = list(csv.reader(io.StringIO(text)))
    assert rows[0] == CSV_COLUMNS
    cli_columns = np.array(rows[1:], dtype=float).T
    run = client.simulate(t_end=0.03, sample_dt=1e-5, **PYTHON_INPUTS)
    assert run["t_s"].shape == (len(rows) - 1,) and len(rows) > 2900
    for index, name in enumerate(CSV_COLUMNS):
        # The CLI prints the shortest text that reads back to the same double, so the
        # parsed CSV must equal the streamed arrays exactly.
        np.testing.assert_array_equal(run[name], cli_columns[index], err_msg=name)
    with open(events_path, newline="") as file:
        cli_events = list(csv.DictReader(file))
    assert len(cli_events) == len(run["events"]) > 0
    for theirs, ours in zip(cli_events, run["events"]):
        assert float(theirs["t_s"]) == ours["t_s"]
        assert theirs["side"] == ours["side"] and theirs["transition"] == ours["transition"]
        assert float(theirs["v_m_s"]) == ours["v_m_s"]
    assert run["summary"]["outcome"] == "completed"
    assert run["summary"]["samples"] == len(rows) - 1


def test_simulate_at_given_times(client):
    run = client.simulate(t_end=0.01, times=[0.0, 0.0025, 0.005, 0.01], events=False)
    np.testing.assert_array_equal(run["t_s"], [0.0, 0.0025, 0.005, 0.01])
    assert run["events"] == []


def test_sweep_points_equal_the_cli_sweep_lines(client):
    points = list(client.sweep("alpha", from_=0.3, to=1.2, steps=10, damping="linear"))
    lines = [json.loads(line) for line in run_cli(
        "sweep", "--param", "alpha", "--from", "0.3", "--to", "1.2", "--steps", "10",
        "--damping", "linear", "--json").splitlines()]
    assert sorted(p["index"] for p in points) == list(range(10))
    by_index = {p["index"]: p for p in points}
    for line in lines:
        ours = by_index[line["index"]]
        for key in ("load_ratio", "status", "x_max_m", "x_min_m", "a_max_m_s2", "a_min_m_s2",
                    "entries_driving", "entries_driven", "cache_key", "params"):
            assert ours[key] == line[key], key


# Both clients build a point's dict from the proto by the same rules (result_json.h and
# gearrattle.flat_json): the same keys and the same values, for a valid point and for one
# whose inputs the server rejected.
def test_a_sweep_with_an_invalid_point_gives_identical_points_from_both_clients(client):
    points = sorted(client.sweep("load_ratio", values=[0.5, 0.0, 0.9], max_periods=400),
                    key=lambda p: p["index"])
    completed = subprocess.run(
        [default_binary("gearrattle"), "--server", ADDRESS, "sweep", "--param", "load_ratio",
         "--values", "0.5,0,0.9", "--max-periods", "400", "--json"],
        capture_output=True, text=True, timeout=120)
    assert completed.returncode == 3, completed.stderr  # an invalid point is exit 3
    lines = [json.loads(line) for line in completed.stdout.splitlines()]
    assert len(points) == len(lines) == 3
    for ours, theirs in zip(points, lines):
        assert set(ours) == set(theirs), ours["index"]
        for key, value in theirs.items():
            if key in ("wall_time_s", "cache_hit"):
                continue  # properties of the call (the second is a cache hit)
            assert ours[key] == value, (ours["index"], key)
    invalid = points[1]
    assert invalid["valid"] is False and "status" not in invalid
    assert invalid["violations"] == [{"field": "model.loading.forces.load_ratio",
                                      "description": invalid["violations"][0]["description"],
                                      "derived": ""}]


def test_collect_sweep_orders_points_into_arrays(client):
    arrays = client.sweep_arrays("load_ratio", values=[0.9, 0.5, 2.0])
    np.testing.assert_array_equal(arrays["load_ratio"], [0.9, 0.5, 2.0])
    assert arrays["status"].tolist() == ["double_sided", "double_sided", "non_impact"]
    assert arrays["x_max_m"].dtype == np.float64
    assert np.all(arrays["valid"])


def test_a_rejected_sweep_point_keeps_its_place_in_the_arrays(client):
    arrays = client.sweep_arrays("load_ratio", values=[0.5, 0.0, 0.7])
    assert arrays["valid"].tolist() == [True, False, True]
    assert arrays["status"].tolist() == ["double_sided", "", "double_sided"]
    assert np.isnan(arrays["x_max_m"][1]) and not np.isnan(arrays["x_max_m"][0])


def test_invalid_inputs_raise_with_every_field_violation(client):
    with pytest.raises(gearrattle.GearRattleError) as error:
        client.steady(mesh_stiffness=-1.0, damping_ratio=1.5)
    assert error.value.code.name == "INVALID_ARGUMENT"
    violations = dict(error.value.violations)
    assert "must be finite and > 0" in violations["model.gear_pair.mesh_stiffness_n_per_m"]
    assert "[0, 1)" in violations["model.gear_pair.damping_ratio"]
    assert "model.gear_pair.damping_ratio" in str(error.value)


def test_simulate_and_sweep_errors_carry_their_violations(client):
    with pytest.raises(gearrattle.GearRattleError) as error:
        client.simulate(t_end=-1.0, sample_dt=1e-3)
    assert error.value.fields == ["t_end_s"]
    with pytest.raises(gearrattle.GearRattleError) as error:
        list(client.sweep("load_ratio", values=[0.5], outer_param="force_amplitude",
                          outer_values=[1000.0]))
    assert error.value.code.name == "INVALID_ARGUMENT"
    assert error.value.fields == ["inner.parameter", "outer.parameter"]
    # The parameter names come from the proto: an unknown one fails before any call.
    with pytest.raises(ValueError, match="load_ratio"):
        list(client.sweep("no_such_axis", values=[1.0]))


def test_misspelt_inputs_fail_before_anything_is_sent(client):
    with pytest.raises(TypeError, match="load_ration"):
        client.steady(load_ration=0.5)
    with pytest.raises(TypeError, match="same input"):
        client.steady(half_backlash_um=50, half_backlash_m=5e-5)
    with pytest.raises(ValueError, match="nonlinear"):
        client.steady(damping="quadratic")


def test_an_unreachable_server_raises_unavailable():
    with gearrattle.Client("127.0.0.1:1", timeout_s=2.0) as nowhere:
        with pytest.raises(gearrattle.GearRattleError) as error:
            nowhere.health()
    assert error.value.code.name in ("UNAVAILABLE", "DEADLINE_EXCEEDED")


def test_plot_orbit_writes_a_png(tmp_path):
    output = tmp_path / "orbit.png"
    subprocess.run([sys.executable, PLOT_SCRIPT, "--server", ADDRESS, "--samples-per-period",
                    "1024", "--output", str(output)], check=True, timeout=120)
    assert output.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.skipif(not (shutil.which("protoc") and shutil.which("grpc_python_plugin")),
                    reason="protoc and grpc_python_plugin are needed to install the package")
def test_pip_install_offline_gives_a_working_package(tmp_path):
    # A copy of client/python, so that the in-tree build leaves nothing in the checkout.
    source = tmp_path / "source"
    shutil.copytree(os.path.join(REPOSITORY, "client", "python"), source,
                    ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    target = tmp_path / "installed"
    environment = dict(os.environ, GEARRATTLE_PROTO_DIR=os.path.join(REPOSITORY, "proto"),
                       PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    environment.pop("PYTHONPATH", None)
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-build-isolation",
                    "--no-deps", "--target", str(target), str(source)], check=True,
                   env=environment, timeout=300)
    # Only the installed copy on the path: no build tree, no source tree.
    environment["PYTHONPATH"] = str(target)
    probe = ("import gearrattle, sys; c = gearrattle.Client(sys.argv[1]); "
             "print(gearrattle.__file__); print(c.steady(load_ratio=2.0)['status'])")
    completed = subprocess.run([sys.executable, "-c", probe, ADDRESS], capture_output=True,
                               text=True, env=environment, cwd=tmp_path, timeout=120,
                               check=True)
    installed_file, status = completed.stdout.split()
    assert installed_file.startswith(str(target))
    assert status == "non_impact"
    # The reproduction module and its console script come with it.
    reproduce = subprocess.run([sys.executable, "-m", "gearrattle.reproduce", "--help"],
                               capture_output=True, text=True, env=environment, cwd=tmp_path,
                               timeout=120, check=True)
    assert "--address" in reproduce.stdout
    assert (target / "bin" / "gearrattle-reproduce-paper").exists()
