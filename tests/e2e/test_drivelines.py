"""Drivelines through the CLI (`driveline --file F`) and the Python `Driveline` type,
against a real server: the three examples of examples/drivelines run with physical
outputs, one answer from either client, bad drivelines named by field in both.

run_with_server.py starts the server and sets GEARRATTLE_SERVER (a missing one fails).
"""

import json
import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from server_process import default_binary, required_server_address  # noqa: E402

ADDRESS = required_server_address("test drivelines against")

import gearrattle  # noqa: E402

REPOSITORY = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
EXAMPLES = os.path.join(REPOSITORY, "examples", "drivelines")
FILES = ["neutral_rattle.json", "idler_train.json", "geared_rotor.json"]

CONTACT_KEYS = {"name", "kind", "owner", "entries_drive", "entries_coast", "impact_rate_drive_hz",
                "impact_rate_coast_hz", "contact_fraction_drive", "contact_fraction_coast",
                "impact_velocity_rms", "impact_velocity_max", "impact_energy_rate_w",
                "rattle_index", "dissipated_power_w"}
BODY_KEYS = {"name", "nominal_speed_rpm", "prescribed", "relative_max_rad", "relative_min_rad",
             "relative_rms_rad", "relative_speed_rms_rad_s", "orders"}


def cli(*args):
    command = [default_binary("gearrattle"), "--server", ADDRESS, *[str(a) for a in args]]
    return subprocess.run(command, capture_output=True, text=True, timeout=240)


def cli_json(*args):
    completed = cli(*args)
    assert completed.returncode == 0, completed.stderr
    return json.loads(completed.stdout)


def cli_json_lines(*args):
    completed = cli(*args, "--json")
    assert completed.returncode == 0, completed.stderr
    return [json.loads(line) for line in completed.stdout.splitlines()]


@pytest.fixture(scope="module")
def client():
    with gearrattle.Client(ADDRESS) as connection:
        yield connection


@pytest.mark.parametrize("name", FILES)
def test_each_example_runs_with_physical_outputs(name):
    d = cli_json("driveline", "--file", os.path.join(EXAMPLES, name), "--json")
    assert d["converged"] or d["averaged_periods"] > 0, d["message"]
    result = d["driveline"]
    assert result["contacts"] and result["bodies"]
    for c in result["contacts"]:
        assert CONTACT_KEYS <= set(c)
        assert c["kind"] in ("mesh", "clutch stage", "bearing")
    for b in result["bodies"]:
        assert BODY_KEYS <= set(b)
        assert len(b["orders"]) == 8
    assert sum(b["prescribed"] for b in result["bodies"]) == 1
    # Mean powers in the fixed frame: input = dissipated + load on a periodic orbit, to
    # 1e-8 of the input as the unit tests hold it. Averaged motion is not periodic: its
    # energy's change over the 300 periods enters as dE / D, so no balance is asserted.
    balance = result["input_power_w"] - result["dissipated_power_w"] - result["load_power_w"]
    if d["converged"]:
        assert abs(balance) <= 1e-8 * result["input_power_w"]
    assert result["input_power_w"] > 0 and result["dissipated_power_w"] > 0
    # The resolved system says what was solved.
    assert len(d["resolved_system"]["clearances"]) == len(result["contacts"])


def test_the_table_has_a_row_per_contact_and_a_total():
    completed = cli("driveline", "--file", os.path.join(EXAMPLES, "neutral_rattle.json"))
    assert completed.returncode == 0, completed.stderr
    for word in ("constant mesh", "1st", "clutch damper drive stage 2", "total", "flywheel (prescribed)",
                 "rattle index"):
        assert word in completed.stdout, word


def test_python_answers_what_the_cli_does(client):
    path = os.path.join(EXAMPLES, "idler_train.json")
    from_cli = cli_json("driveline", "--file", path, "--json")
    line = gearrattle.Driveline.from_file(path)
    from_python = client.driveline(line)
    for key in ("driveline", "resolved_system", "cache_key", "multiplicity", "converged"):
        assert from_python[key] == from_cli[key], key
    assert from_python["cache_hit"]
    # Another speed is another system, and another answer.
    slower = client.driveline(line.with_excitation(speed_rpm=1000))
    assert slower["cache_key"] != from_cli["cache_key"]
    # rpm to rad/s and back: two roundings.
    assert slower["driveline"]["bodies"][0]["nominal_speed_rpm"] == pytest.approx(1000, rel=1e-15)


def test_bad_drivelines_name_the_field_in_both_clients(client, tmp_path):
    with open(os.path.join(EXAMPLES, "idler_train.json"), encoding="utf-8") as f:
        d = json.load(f)
    d["meshes"][1]["driven"] = "idler"  # a mesh of a body with itself
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))
    refused = cli("driveline", "--file", bad)
    assert refused.returncode == 3 and "driveline.meshes[1].driven" in refused.stderr
    with pytest.raises(gearrattle.GearRattleError) as e:
        client.driveline(d)
    assert e.value.code.name == "INVALID_ARGUMENT"
    assert "driveline.meshes[1].driven" in str(e.value)
    # An unknown key is the client's to refuse, before any call.
    d["meshes"][1]["teeth"] = 3
    with pytest.raises(ValueError):
        gearrattle.Driveline.from_dict(d)
    bad.write_text(json.dumps(d))
    assert cli("driveline", "--file", bad).returncode == 2


def test_a_sweep_gives_each_point_in_order_in_both_clients(client):
    path = os.path.join(EXAMPLES, "idler_train.json")
    completed = cli("driveline", "--file", path, "--sweep", "speed_rpm", "--from", 500, "--to", 1500,
                    "--steps", 3, "--json")
    assert completed.returncode == 0, completed.stderr
    lines = [json.loads(line) for line in completed.stdout.splitlines()]
    assert [p["index"] for p in lines] == [0, 1, 2]
    assert [p["value"] for p in lines] == [500, 1000, 1500]
    for p in lines:
        assert p["converged"] or p["averaged_periods"] > 0
        assert p["driveline"]["bodies"][0]["nominal_speed_rpm"] == pytest.approx(p["value"], rel=1e-15)
    points = client.driveline_sweep(path, "speed_rpm", from_=500, to=1500, steps=3)
    assert [p["driveline"] for p in points] == [p["driveline"] for p in lines]
    # A value the driveline rejects is that point's, named; the others are answered.
    stages = client.driveline_sweep(os.path.join(EXAMPLES, "neutral_rattle.json"),
                                    "couplings[clutch damper].drive_stages[1].stiffness_nm_per_rad",
                                    values=[20.0, 900.0])
    assert stages[0]["invalid"][0]["field"] == "driveline.couplings[0].drive_stages[1].stiffness_nm_per_rad"
    assert "driveline" in stages[1]
    refused = cli("driveline", "--file", path, "--sweep", "bodies[9].drag_torque_nm", "--values", "1")
    assert refused.returncode == 3 and "inner.system_parameter" in refused.stderr


def test_the_gearbox_coupled_mode_solves_the_gears_as_one_driveline():
    gearbox = os.path.join(REPOSITORY, "examples", "gearbox", "idle_5speed.json")
    d = cli_json("gearbox", "--file", gearbox, "--coupled", "--json")
    names = [c["name"] for c in d["driveline"]["contacts"]]
    assert names == ["1st", "2nd", "3rd", "5th", "reverse idler", "constant mesh"]
    bodies = {b["name"]: b for b in d["driveline"]["bodies"]}
    # The countershaft turns at the file's shaft speed (the input at 800 x 38 / 20).
    assert bodies["countershaft"]["nominal_speed_rpm"] == pytest.approx(800, rel=1e-14)
    assert bodies["input shaft"]["prescribed"]
    table = cli("gearbox", "--file", gearbox, "--coupled")
    assert table.returncode == 0 and "total (coupled)" in table.stdout


def test_lyapunov_and_continue_take_a_driveline_file():
    path = os.path.join(EXAMPLES, "geared_rotor.json")
    d = cli_json("lyapunov", "--driveline", path, "--transient-periods", 50, "--periods", 100, "--json")
    assert len(d["exponents"]) == 6  # 2N: the pinion's angle and translation, the gear's angle
    assert d["driveline"]["excitation"]["body"] == "motor"
    completed = cli("continue", "--driveline", path, "--param", "excitation_scale", "--from", 1,
                    "--to", 0.8, "--max-points", 4, "--json")
    assert completed.returncode == 0, completed.stderr
    lines = [json.loads(line) for line in completed.stdout.splitlines()]
    assert len(lines) >= 2 and lines[0]["value"] == 1


def test_sweep_takes_a_driveline_over_two_paths():
    path = os.path.join(EXAMPLES, "idler_train.json")
    completed = cli("sweep", "--driveline", path, "--param", "speed_rpm", "--values", "500,1000",
                    "--outer-param", "bodies[idler].drag_torque_nm", "--outer-values", "0.05,0.1", "--json")
    assert completed.returncode == 0, completed.stderr
    lines = [json.loads(line) for line in completed.stdout.splitlines()]
    assert [(p["outer_value"], p["value"]) for p in lines] == [(0.05, 500), (0.05, 1000), (0.1, 500), (0.1, 1000)]
    # The inner axis alone is `driveline --sweep`'s, point for point.
    alone = cli_json_lines("driveline", "--file", path, "--sweep", "speed_rpm", "--values", "500,1000")
    assert [p["driveline"] for p in lines[:2]] == [p["driveline"] for p in alone]
    # Each body's relative speed swings about zero, its RMS inside its extrema.
    for body in lines[0]["driveline"]["bodies"][1:]:
        assert body["relative_speed_min_rad_s"] < 0 < body["relative_speed_max_rad_s"]
        assert body["relative_speed_rms_rad_s"] <= max(-body["relative_speed_min_rad_s"],
                                                       body["relative_speed_max_rad_s"])
    refused = cli("sweep", "--driveline", path, "--system", path, "--param", "speed_rpm", "--values", "500")
    assert refused.returncode == 2 and "--driveline conflicts with --system" in refused.stderr
