"""Coupled systems through the CLI (`steady --system F`) and the Python `System` type,
against a real server: the contract keys of docs/cli.md, one answer from either client,
bad systems named by field in both, and the file's frequency overridden by the flag.

run_with_server.py starts the server and sets GEARRATTLE_SERVER (a missing one fails).
"""

import json
import math
import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from server_process import default_binary, required_server_address  # noqa: E402

ADDRESS = required_server_address("test coupled systems against")

import gearrattle  # noqa: E402

REPOSITORY = os.path.normpath(os.path.join(os.path.dirname(__file__), "..", ".."))
NLVIB = os.path.join(REPOSITORY, "examples", "systems", "nlvib_two_dof.json")
# W = 0.66 rad/s: from rest the orbit hits the stop (docs/systems.md).
IMPACTING_HZ = 0.66 / (2 * math.pi)

STEADY_KEYS = {"outcome", "converged", "multiplicity", "floquet_multipliers", "stable",
               "grazing", "input_power_w", "dissipated_power_w", "cache_key", "strobe_state",
               "coordinates", "clearances"}
COORDINATE_KEYS = {"name", "max", "min", "rms", "fourier_amplitudes"}
CLEARANCE_KEYS = {"name", "entries_upper", "entries_lower", "contact_fraction_upper",
                  "contact_fraction_lower", "impact_rate_hz", "impact_velocity_rms",
                  "impact_velocity_max", "dissipated_power_w"}


def cli(*args):
    command = [default_binary("gearrattle"), "--server", ADDRESS, *[str(a) for a in args]]
    return subprocess.run(command, capture_output=True, text=True, timeout=120)


def cli_json(*args):
    completed = cli(*args)
    assert completed.returncode == 0, completed.stderr
    return json.loads(completed.stdout)


@pytest.fixture(scope="module")
def client():
    with gearrattle.Client(ADDRESS) as connection:
        yield connection


def test_steady_system_json_carries_the_contract_keys():
    s = cli_json("steady", "--system", NLVIB, "--frequency-hz", IMPACTING_HZ, "--json")
    assert STEADY_KEYS <= set(s)
    assert s["outcome"] == "converged" and s["converged"]
    assert len(s["strobe_state"]) == 4  # 2N: q then q'
    assert len(s["floquet_multipliers"]) == 4
    assert all(len(mu) == 2 for mu in s["floquet_multipliers"])  # [re, im]
    assert [c["name"] for c in s["coordinates"]] == ["q1", "q2"]
    for c in s["coordinates"]:
        assert set(c) >= COORDINATE_KEYS and len(c["fourier_amplitudes"]) == 9
    assert [c["name"] for c in s["clearances"]] == ["stop"]
    assert set(s["clearances"][0]) >= CLEARANCE_KEYS
    assert s["clearances"][0]["entries_upper"] >= 1  # it hits the stop at this frequency
    # The flag replaced the file's 0.12 Hz, and the output says what was solved.
    assert s["system"]["forcing"]["frequency_hz"] == IMPACTING_HZ
    # The stop's largest excursion: q1 beyond 1, the stop's position.
    assert s["coordinates"][0]["max"] > 1.0


def test_the_table_names_every_coordinate_and_clearance():
    completed = cli("steady", "--system", NLVIB, "--frequency-hz", IMPACTING_HZ)
    assert completed.returncode == 0, completed.stderr
    for word in ("outcome", "converged", "q1", "q2", "stop"):
        assert word in completed.stdout


def test_python_answers_what_the_cli_does(client):
    from_cli = cli_json("steady", "--system", NLVIB, "--frequency-hz", IMPACTING_HZ, "--json")
    system = gearrattle.System.from_file(NLVIB)
    from_python = client.steady(system=system, frequency_hz=IMPACTING_HZ)
    for key in ("strobe_state", "floquet_multipliers", "coordinates", "clearances",
                "input_power_w", "multiplicity", "cache_key", "system"):
        assert from_python[key] == from_cli[key], key
    # A dict works as well as the type.
    again = client.steady(system=system.with_frequency(IMPACTING_HZ).to_dict())
    assert again["cache_key"] == from_cli["cache_key"] and again["cache_hit"]


def test_lyapunov_gives_all_2n_exponents_and_a_verdict_in_both_clients(client):
    args = ("lyapunov", "--system", NLVIB, "--frequency-hz", IMPACTING_HZ,
            "--transient-periods", 200, "--periods", 400)
    from_cli = cli_json(*args, "--json")
    assert len(from_cli["exponents"]) == 4 and from_cli["verdict"] == "periodic"
    # Sorted, and their sum the damping's trace rate, -trace(M^-1 C) = -0.09 (the stop
    # has no damping): 1e-9 for the round-off of 400 sums.
    assert from_cli["exponents"] == sorted(from_cli["exponents"], reverse=True)
    assert abs(sum(from_cli["exponents"]) + 0.09) < 1e-9
    from_python = client.lyapunov(system=gearrattle.System.from_file(NLVIB),
                                  frequency_hz=IMPACTING_HZ, transient_periods=200, periods=400)
    assert list(from_python["exponents"]) == from_cli["exponents"]
    assert from_python["cache_key"] == from_cli["cache_key"] and from_python["cache_hit"]
    table = cli(*args)
    assert table.returncode == 0 and "lambda_4" in table.stdout


def test_continue_streams_the_branch_with_its_events_in_both_clients(client):
    w_from, w_to = 0.8 / (2 * math.pi), 0.5 / (2 * math.pi)
    completed = cli("continue", "--system", NLVIB, "--param", "frequency_hz", "--from", w_from,
                    "--to", w_to, "--json")
    assert completed.returncode == 0, completed.stderr
    lines = [json.loads(line) for line in completed.stdout.splitlines()]
    for key in ("value", "event", "stable", "multiplicity", "floquet_multipliers",
                "strobe_state", "coordinates"):
        assert key in lines[0], key
    events = [p["event"] for p in lines if p["event"]]
    # docs/systems.md: a grazing and a fold at the contact-free response's grazing, the
    # upper fold, two period doublings, two Neimark-Sacker points, the second grazing.
    for event, count in (("fold", 2), ("grazing", 2), ("period_doubling", 2),
                         ("neimark_sacker", 2)):
        assert events.count(event) == count, (event, events)
    branch = client.continuation("frequency_hz", w_from, w_to,
                                 system=gearrattle.System.from_file(NLVIB))
    assert branch["summary"]["end"] == "left_interval"
    assert list(branch["value"]) == [p["value"] for p in lines]
    assert branch["points"][10]["coordinates"] == lines[10]["coordinates"]
    # Each doubling comes with the start of its period-2 branch (2N entries), in both.
    doublings = [i for i, p in enumerate(lines) if p["event"] == "period_doubling"]
    for i in doublings:
        assert len(lines[i]["doubled_branch_start"]) == 4
        assert branch["points"][i]["doubled_branch_start"] == lines[i]["doubled_branch_start"]
        assert branch["points"][i]["doubled_branch_value"] == lines[i]["doubled_branch_value"]
    # A gear pair's parameter is no path of a system: the server names the field.
    refused = cli("continue", "--system", NLVIB, "--param", "load_ratio", "--from", 1, "--to", 2)
    assert refused.returncode == 3 and "continuation.system_parameter" in refused.stderr


def test_sweep_gives_each_point_in_both_clients():
    completed = cli("sweep", "--system", NLVIB, "--param", "excitation_scale", "--values",
                    "0.5,1,1.5", "--frequency-hz", IMPACTING_HZ, "--json")
    assert completed.returncode == 0, completed.stderr
    lines = [json.loads(line) for line in completed.stdout.splitlines()]
    assert [p["excitation_scale"] for p in lines] == [0.5, 1.0, 1.5]
    assert all(p["valid"] and "coordinates" in p for p in lines)
    # The point at scale 1 is the file's system at that frequency: SteadyState's answer.
    steady = cli_json("steady", "--system", NLVIB, "--frequency-hz", IMPACTING_HZ, "--json")
    assert lines[1]["cache_key"] == steady["cache_key"]
    assert lines[1]["strobe_state"] == steady["strobe_state"]
    with gearrattle.Client(ADDRESS) as client:
        points = sorted(client.sweep("excitation_scale", values=[0.5, 1, 1.5],
                                     system=gearrattle.System.from_file(NLVIB),
                                     frequency_hz=IMPACTING_HZ), key=lambda p: p["index"])
    assert [p["strobe_state"] for p in points] == [p["strobe_state"] for p in lines]


def test_orbit_finds_an_unstable_orbit_of_the_branch_in_both_clients(client, tmp_path):
    # A point of the middle branch (unstable, between the folds) from the continuation,
    # and a guess 1e-3 off it in q: shooting returns to it.
    w_from, w_to = 0.8 / (2 * math.pi), 0.5 / (2 * math.pi)
    branch = client.continuation("frequency_hz", w_from, w_to,
                                 system=gearrattle.System.from_file(NLVIB))
    point = next(p for p in branch["points"]
                 if not p["stable"] and not p["event"] and 0.68 < p["value"] * 2 * math.pi < 0.73)
    z = point["strobe_state"]
    system = gearrattle.System.from_file(NLVIB).with_frequency(point["value"])
    system.initial_state = {"q": [z[0] + 1e-3, z[1] - 1e-3], "v": z[2:]}
    path = tmp_path / "guess.json"
    path.write_text(json.dumps(system.to_dict()))
    from_cli = cli_json("orbit", "--system", path, "--json")
    assert from_cli["converged"] and not from_cli["stable"]
    # Both corrected to 1e-10 of the scaled residual (docs/systems.md).
    assert max(abs(a - b) for a, b in zip(from_cli["strobe_state"], z)) < 1e-8
    from_python = client.periodic_orbit(system=system)
    assert from_python["strobe_state"] == from_cli["strobe_state"]
    assert from_python["cache_hit"]


def bad_system(tmp_path, spoil):
    with open(NLVIB, encoding="utf-8") as f:
        system = json.load(f)
    spoil(system)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(system))
    return system, path


BAD = [
    ("system.mass", lambda s: s["mass"][1].__setitem__(1, -1.0)),
    ("system.stiffness[0].values[1]", lambda s: s["stiffness"][0].__setitem__(1, -0.5)),
    ("system.clearances[0].lower", lambda s: s["clearances"][0].update(lower=2.0)),
    ("system.forcing.harmonics[0].amplitude", lambda s: s["forcing"]["harmonics"][0].update(amplitude=[0.1])),
]


@pytest.mark.parametrize("field,spoil", BAD, ids=[b[0] for b in BAD])
def test_a_bad_system_is_named_by_field_in_both_clients(client, tmp_path, field, spoil):
    system, path = bad_system(tmp_path, spoil)
    completed = cli("steady", "--system", path)
    assert completed.returncode == 3, completed.stderr  # the server said no
    assert field in completed.stderr
    with pytest.raises(gearrattle.GearRattleError) as error:
        client.steady(system=system)
    assert error.value.code.name == "INVALID_ARGUMENT"
    assert field in error.value.fields


def test_a_malformed_file_and_a_gear_pair_flag_are_usage_errors(tmp_path):
    _, path = bad_system(tmp_path, lambda s: s.update(masses=[[1]]))
    completed = cli("steady", "--system", path)
    assert completed.returncode == 2 and "unknown key 'masses'" in completed.stderr
    completed = cli("steady", "--system", NLVIB, "--load-ratio", "0.5")
    assert completed.returncode == 2 and "only --frequency-hz" in completed.stderr


def test_simulate_streams_the_same_motion_to_both_clients(client, tmp_path):
    period = 2 * math.pi / 0.66
    t_end = 30 * period
    events = tmp_path / "events.csv"
    completed = cli("simulate", "--system", NLVIB, "--frequency-hz", IMPACTING_HZ,
                    "--t-end", t_end, "--sample-dt", period / 8, "--events", events)
    assert completed.returncode == 0, completed.stderr
    lines = completed.stdout.splitlines()
    assert lines[0] == "t,q1,q2,v_q1,v_q2,a_q1,a_q2,contact_stop"
    rows = [[float(x) for x in line.split(",")] for line in lines[1:]]
    assert len(rows) == 30 * 8 + 1
    from_python = client.simulate(t_end, sample_dt=period / 8, frequency_hz=IMPACTING_HZ,
                                  system=gearrattle.System.from_file(NLVIB))
    assert from_python["coordinates"] == ["q1", "q2"]
    assert from_python["q"].shape == (len(rows), 2)
    # Both clients print the server's doubles; CSV's shortest round-trip text reads back exact.
    assert [r[1] for r in rows] == list(from_python["q"][:, 0])
    assert [int(r[7]) for r in rows] == list(from_python["contact"][:, 0])
    # The stop is reached after the transient, and q1 is past it in contact.
    event_lines = events.read_text().splitlines()
    assert event_lines[0] == "t,clearance,stop,transition,gap_rate"
    assert len(event_lines) - 1 == len(from_python["events"]) > 0
    first = from_python["events"][0]
    assert first["clearance"] == "stop" and first["transition"] == "enter" and first["gap_rate"] > 0
    in_contact = from_python["contact"][:, 0] == 1
    assert all(from_python["q"][in_contact, 0] > 1.0)
    # The last sample is at t_end: the final state, up to the rounding of t_end - n T
    # (the sample may come from the last arc's closed form, a few ulps before its end).
    assert from_python["summary"]["final_state"][:2] == pytest.approx(list(from_python["q"][-1]),
                                                                       rel=1e-12)
    # A bad request is named by field in both.
    completed = cli("simulate", "--system", NLVIB, "--t-end", 1e13, "--sample-dt", 1e12)
    assert completed.returncode == 3 and "t_end_s" in completed.stderr, completed.stderr
    with pytest.raises(gearrattle.GearRattleError) as error:
        client.simulate(1e13, sample_dt=1e12, system=gearrattle.System.from_file(NLVIB))
    assert "t_end_s" in error.value.fields


def test_a_stops_position_is_swept_and_continued_by_its_path_in_both_clients(client):
    completed = cli("sweep", "--system", NLVIB, "--frequency-hz", IMPACTING_HZ, "--param",
                    "clearances[stop].upper", "--values", "0.9,1.1", "--json")
    assert completed.returncode == 0, completed.stderr
    points = [json.loads(line) for line in completed.stdout.splitlines()]
    assert [p["clearances[stop].upper"] for p in points] == [0.9, 1.1]
    from_python = sorted(client.sweep("clearances[stop].upper", values=[0.9, 1.1],
                                      frequency_hz=IMPACTING_HZ,
                                      system=gearrattle.System.from_file(NLVIB)),
                         key=lambda p: p["index"])
    assert [p["strobe_state"] for p in from_python] == [p["strobe_state"] for p in points]
    assert all(p["cache_hit"] for p in from_python)  # the same systems, the same keys
    branch = list(client.continuation_points("stiffness[0][1]", -1.0, -0.9, frequency_hz=IMPACTING_HZ,
                                             system=gearrattle.System.from_file(NLVIB)))
    assert branch[-1]["summary"]["end"] == "left_interval"
    assert branch[0]["parameter"] == "stiffness[0][1]" and branch[0]["value"] == -1.0
    refused = cli("sweep", "--system", NLVIB, "--param", "clearances[bump].upper", "--values", "1")
    assert refused.returncode == 3 and "inner.system_parameter" in refused.stderr


def test_a_basin_is_a_grid_over_two_starts_in_both_clients(client):
    """NLvib at 0.754 rad/s has a period-1 and a period-2 orbit; starts on a 3 x 2 grid
    reach both, in the grid's order, the same from the CLI, sharded, and Python."""
    grid = ["--frequency-hz", 0.12, "--param", "initial_state.q[q1]", "--values", "-1,0,1",
            "--outer-param", "initial_state.v[0]", "--outer-values", "-1,1", "--json"]
    completed = cli("sweep", "--system", NLVIB, *grid)
    assert completed.returncode == 0, completed.stderr
    lines = [json.loads(line) for line in completed.stdout.splitlines()]
    assert [(p["index"], p["outer_index"]) for p in lines] == [(i, i // 3) for i in range(6)]
    assert [p["initial_state.q[q1]"] for p in lines] == [-1.0, 0.0, 1.0] * 2
    assert [p["initial_state.v[0]"] for p in lines] == [-1.0] * 3 + [1.0] * 3
    assert {p["multiplicity"] for p in lines} == {1, 2}
    sharded = cli("sweep", "--system", NLVIB, *grid, "--shards", "2")
    assert sharded.returncode == 0, sharded.stderr
    assert [json.loads(line)["cache_key"] for line in sharded.stdout.splitlines()] == [
        p["cache_key"] for p in lines]
    from_python = sorted(client.sweep("initial_state.q[q1]", values=[-1, 0, 1],
                                      outer_param="initial_state.v[0]", outer_values=[-1, 1],
                                      frequency_hz=0.12, system=gearrattle.System.from_file(NLVIB)),
                         key=lambda p: p["index"])
    assert [p["strobe_state"] for p in from_python] == [p["strobe_state"] for p in lines]
    assert from_python[4]["outer_value"] == 1.0
    refused = cli("continue", "--system", NLVIB, "--param", "initial_state.q[0]", "--from", "0",
                  "--to", "1")
    assert refused.returncode == 3 and "continuation.system_parameter" in refused.stderr


def test_bifurcation_draws_a_systems_diagram_in_both_clients(client):
    args = ("bifurcation", "--system", NLVIB, "--frequency-hz", IMPACTING_HZ, "--param",
            "clearances[stop].stiffness", "--values", "100,-1,50", "--transient-periods", 800,
            "--periods", 100, "--strobe-points", 3, "--json")
    completed = cli(*args)
    assert completed.returncode == 3, completed.stderr  # one value is invalid
    lines = [json.loads(line) for line in completed.stdout.splitlines()]
    assert [p["valid"] for p in lines] == [True, False, True]
    assert lines[1]["violations"][0]["field"] == "system.clearances[0].stiffness"
    assert len(lines[0]["exponents"]) == 4 and len(lines[0]["strobe_states"]) == 3
    assert all(len(state) == 4 for state in lines[0]["strobe_states"])
    from_python = list(client.bifurcation("clearances[stop].stiffness", values=[100, -1, 50],
                                          frequency_hz=IMPACTING_HZ, transient_periods=800,
                                          periods=100, strobe_points=3,
                                          system=gearrattle.System.from_file(NLVIB)))
    assert from_python[0]["strobe_states"].shape == (3, 4)
    assert list(from_python[2]["exponents"]) == lines[2]["exponents"]
    assert from_python[2]["cache_hit"]  # the CLI's run stored every value
