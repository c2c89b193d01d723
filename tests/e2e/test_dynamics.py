"""End-to-end: the dynamics contract of the CLI (steady's Floquet keys, continue,
lyapunov, bifurcation, orbit) and of the Python client, against a real server.

The numbers checked are physical (fold frequencies bracketed by brute-force sweeps,
a saddle between two attractors, chaos where the steady state does not converge); the
CLI and the Python client must agree to the last bit, since both print the server's
doubles.
"""

import json
import math

import numpy as np
import pytest

from gearrattle import Client, GearRattleError

GSLD5 = ["--damping", "linear", "--load-ratio", "5"]


def json_lines(result):
    assert result.returncode == 0, result.stderr
    return [json.loads(line) for line in result.stdout.splitlines()]


def test_steady_json_has_the_multipliers_largest_first_and_the_verdict(cli, server):
    [steady] = json_lines(cli("steady", "--json", "--frequency-hz", "1000", "--load-ratio",
                              "0.9", server=server.address))
    assert steady["multiplicity"] == 2
    pairs = steady["floquet_multipliers"]
    assert len(pairs) == 2 and all(len(pair) == 2 for pair in pairs)
    moduli = [math.hypot(re, im) for re, im in pairs]
    assert moduli[0] >= moduli[1]
    assert steady["stable"] is (moduli[0] < 1.0)
    assert steady["stable"] is True


def test_continue_streams_the_branch_with_its_two_folds_and_contract_keys(cli, server):
    points = json_lines(cli("continue", "--param", "frequency_hz", "--from", "2000", "--to",
                            "9000", "--json", *GSLD5, server=server.address))
    keys = {"value", "frequency_hz", "strobe_x_m", "strobe_v_m_s", "multiplicity",
            "floquet_multipliers", "stable", "status", "x_max_m", "x_min_m",
            "entries_driving", "entries_driven", "event"}
    for point in points:
        assert keys <= point.keys()
        assert point["event"] in (None, "fold", "period_doubling", "neimark_sacker", "grazing")
    assert [p["index"] for p in points] == list(range(len(points)))
    assert points[0]["value"] == 2000.0
    assert points[-1]["value"] >= 9000.0 or len(points) == 200
    folds = [i for i, p in enumerate(points) if p["event"] == "fold"]
    assert len(folds) == 2
    # Between the two folds (in branch order) the branch is a saddle; elsewhere stable.
    for i, point in enumerate(points):
        if point["event"] is None:
            assert point["stable"] is not (folds[0] < i < folds[1]), point["value"]


def test_folds_bracket_the_jumps_of_up_and_down_sweeps(cli, server):
    points = json_lines(cli("continue", "--param", "frequency_hz", "--from", "4000", "--to",
                            "7000", "--json", *GSLD5, server=server.address))
    upper, lower = [p["value"] for p in points if p["event"] == "fold"]
    jumps = {}
    for direction in ("forward", "backward"):
        sweep = json_lines(cli("sweep", "--param", "frequency_hz", "--from", "4000", "--to",
                               "7000", "--steps", "61", "--continuation", direction,
                               "--samples-per-period", "64", "--json", *GSLD5,
                               server=server.address))
        # The jump: x_max changes by > 0.03 b between neighbours (the smooth parts by
        # < 0.005 b per 50 Hz step, the jumps by ~0.08 b).
        jumps[direction] = [(a["value"], b["value"]) for a, b in zip(sweep, sweep[1:])
                            if abs(a["x_max_m"] - b["x_max_m"]) > 0.03 * 5e-5]
    [(below_up, above_up)] = jumps["forward"]
    [(below_down, above_down)] = jumps["backward"]
    assert below_up <= upper <= above_up
    assert below_down <= lower <= above_down


def test_lyapunov_tells_chaos_from_a_periodic_orbit(cli, server):
    [chaos] = json_lines(cli("lyapunov", "--frequency-hz", "1000", "--load-ratio", "0.3",
                             "--periods", "4000", "--json", server=server.address))
    assert chaos["verdict"] == "chaotic"
    assert chaos["multiplicity"] is None
    assert chaos["exponents"][0] > 0 > chaos["exponents"][1]
    assert 0 < chaos["contact_fraction"] < 1
    [periodic] = json_lines(cli("lyapunov", "--frequency-hz", "1000", "--load-ratio", "0.9",
                                "--periods", "4000", "--json", server=server.address))
    assert periodic["verdict"] == "periodic"
    assert periodic["multiplicity"] == 2
    assert periodic["exponents"][0] < 0


def test_bifurcation_lines_have_the_contract_keys_in_pass_order(cli, server):
    lines = json_lines(cli("bifurcation", "--param", "frequency_hz", "--from", "3000", "--to",
                           "3100", "--steps", "3", "--direction", "both", "--strobe-points",
                           "6", "--json", server=server.address))
    assert [line["direction"] for line in lines] == ["up"] * 3 + ["down"] * 3
    assert [line["value"] for line in lines] == [3000, 3050, 3100, 3100, 3050, 3000]
    for line in lines:
        assert {"value", "frequency_hz", "direction", "strobe_x_m", "lyapunov_max",
                "verdict"} <= line.keys()
        assert len(line["strobe_x_m"]) == 6
        assert line["verdict"] in ("periodic", "quasi_periodic", "chaotic", "not_settled")


def test_orbit_finds_the_saddle_and_the_python_client_the_same_bits(cli, server):
    flags = GSLD5 + ["--frequency-hz", "5400", "--x0-m", "4.88e-5", "--v0-m-s", "0.012"]
    [orbit] = json_lines(cli("orbit", "--json", *flags, server=server.address))
    assert orbit["converged"] is True and orbit["stable"] is False
    assert orbit["floquet_multipliers"][0][0] > 1.0
    with Client(server.address) as client:
        again = client.periodic_orbit(damping="linear", load_ratio=5, frequency_hz=5400,
                                      x0_m=4.88e-5, v0_m_s=0.012)
    assert again["strobe_x_m"] == orbit["strobe_x_m"]
    assert again["multipliers"][0] == complex(*orbit["floquet_multipliers"][0])


def test_python_continuation_and_diagram_arrays_match_the_cli(cli, server):
    with Client(server.address) as client:
        branch = client.continuation("frequency_hz", 2000, 9000, damping="linear", load_ratio=5)
        diagram = client.bifurcation_arrays("frequency_hz", from_=3000, to=3100, steps=3,
                                            direction="up", strobe_points=6)
        attractor = client.lyapunov(frequency_hz=1000, load_ratio=0.3, periods=4000)
    points = json_lines(cli("continue", "--param", "frequency_hz", "--from", "2000", "--to",
                            "9000", "--json", *GSLD5, server=server.address))
    assert np.array_equal(branch["value"], [p["value"] for p in points])
    assert list(branch["event"]) == [p["event"] or "" for p in points]
    assert branch["floquet_multipliers"].shape == (len(points), 2)
    assert branch["summary"]["end"] == "left_interval"
    assert diagram["strobe_x_m"].shape == (3, 6)
    assert list(diagram["direction"]) == ["up"] * 3
    assert attractor["verdict"] == "chaotic" and attractor["exponents"].shape == (2,)


def test_bad_dynamics_requests_name_the_flag_and_exit_3(cli, server):
    result = cli("continue", "--param", "x0_m", "--from", "0", "--to", "1e-5",
                 server=server.address)
    assert result.returncode == 3
    assert "--param" in result.stderr and "continuation.parameter" in result.stderr
    result = cli("lyapunov", "--periods", "1", server=server.address)
    assert result.returncode == 3 and "--periods" in result.stderr
    result = cli("bifurcation", "--param", "frequency_hz", "--from", "1", "--to", "2",
                 "--steps", "3", "--direction", "sideways", server=server.address)
    assert result.returncode == 2 and "--direction" in result.stderr
    with Client(server.address) as client, pytest.raises(GearRattleError) as error:
        client.lyapunov(periods=1)
    assert "options.periods" in str(error.value)


def test_the_dynamics_figures_are_drawn_through_the_service(server, tmp_path):
    """python -m gearrattle.dynamics_figures: every PNG of docs/dynamics.md, and the
    summary's folds where continuation puts them (the docs quote 5685.586 and
    4989.411 Hz)."""
    import subprocess
    import sys
    out = tmp_path / "dynamics"
    run = subprocess.run([sys.executable, "-m", "gearrattle.dynamics_figures", "--address",
                          server.address, "--out", str(out)], capture_output=True, text=True,
                         timeout=280)
    assert run.returncode == 0, run.stderr
    for name in ("frc_gsld_alpha5", "diagram_frequency_defaults", "diagram_alpha_1khz",
                 "basin_gsld_alpha5_5400hz"):
        assert (out / f"{name}.png").stat().st_size > 10_000, name
    summary = json.loads((out / "summary.json").read_text())
    upper, lower = summary["frequency_response"]["folds_hz"]
    # Located to ~1e-10 relative; 1e-3 Hz is the docs' rounding.
    assert abs(upper - 5685.586) < 1e-3 and abs(lower - 4989.411) < 1e-3
    assert summary["basin_attractors"] == 2
    verdicts = dict(zip(summary["alpha_table"]["load_ratio"], summary["alpha_table"]["verdict"]))
    assert verdicts[0.3] == "chaotic" and verdicts[0.9] == "periodic"
