"""End-to-end: the time-varying mesh stiffness contract of the CLI (--mesh-frequency-hz,
--contact-ratio, --single-tooth-stiffness, --double-tooth-stiffness, --mesh-phase-rad,
--transmission-error-harmonic) and of the Python client, against a real server.

What is checked is physical: the non-impact orbit's multipliers against Meissner's
closed form (numpy, independent of the server's arcs), the constant model recovered
exactly when K1 = K2, the common period of mesh and forcing, and the clear refusal of an
incommensurate pair.
"""

import json
import math

import numpy as np
import pytest

from gearrattle import Client, GearRattleError

WAVE = ["--single-tooth-stiffness", "0.8e8", "--double-tooth-stiffness", "1.2e8",
        "--contact-ratio", "1.6"]


def json_lines(result):
    assert result.returncode == 0, result.stderr
    return [json.loads(line) for line in result.stdout.splitlines()]


def expm(a, t):
    """exp(A t) of a 2x2 matrix with distinct eigenvalues, by its eigen-decomposition."""
    values, vectors = np.linalg.eig(a)
    return (vectors @ np.diag(np.exp(values * t)) @ np.linalg.inv(vectors)).real


def test_steady_json_reports_meissners_multipliers_for_a_non_impact_orbit(cli, server):
    [steady] = json_lines(cli("steady", "--json", "--frequency-hz", "1500",
                              "--mesh-frequency-hz", "1500", "--mesh-phase-rad", "0.3",
                              "--load-ratio", "5", *WAVE, server=server.address))
    assert steady["converged"] and steady["status"] == "non_impact"
    r = steady["resolved"]
    wave = r["mesh_wave"]
    assert wave["mean_stiffness_n_per_m"] == pytest.approx(1.04e8, rel=1e-15)
    assert r["stiffness_n_per_m"] == wave["mean_stiffness_n_per_m"]
    m, c, period = r["mass_kg"], r["damping_n_s_per_m"], r["period_s"]

    def a(k):  # balanced state (x, v / w_n): the same eigenvalues, better conditioned
        wn = math.sqrt(k / m)
        return np.array([[0.0, wn], [-k / (m * wn), -c / m]]), wn

    # Each factor in its own balanced frame, then back to (x, v).
    def transition(k, t):
        matrix, wn = a(k)
        scale = np.diag([1.0, wn])
        return scale @ expm(matrix, t) @ np.linalg.inv(scale)

    monodromy = transition(0.8e8, 0.4 * period) @ transition(1.2e8, 0.6 * period)
    expected = sorted(np.linalg.eigvals(monodromy), key=lambda z: (-abs(z), -z.imag))
    got = [complex(re, im) for re, im in steady["floquet_multipliers"]]
    for mu, want in zip(got, expected):
        # numpy's eigen-decomposition against the server's closed-form arcs: 1e-9 of |mu|
        # is far above either's round-off and far below any physical change.
        assert abs(mu - want) < 1e-9 * abs(expected[0]), (mu, want)
    assert sum(steady["floquet_log_moduli"]) == pytest.approx(-(c / m) * period, rel=1e-12)


def test_equal_stiffness_levels_are_the_constant_model_with_its_cache_key(cli, server):
    [constant] = json_lines(cli("steady", "--json", "--frequency-hz", "1000",
                                server=server.address))
    [waved] = json_lines(cli("steady", "--json", "--frequency-hz", "1000",
                             "--mesh-frequency-hz", "2345.6", "--single-tooth-stiffness", "1e8",
                             "--double-tooth-stiffness", "1e8", server=server.address))
    assert waved["cache_key"] == constant["cache_key"]
    for key in ("strobe_x_m", "strobe_v_m_s", "x_max_m", "x_min_m"):
        assert waved[key] == constant[key], key


def test_the_common_period_of_mesh_and_forcing_with_a_transmission_error(cli, server):
    [steady] = json_lines(cli("steady", "--json", "--frequency-hz", "3000",
                              "--mesh-frequency-hz", "7500", "--load-ratio", "0.5", *WAVE,
                              "--transmission-error-harmonic", "1:1e-6:0.4",
                              server=server.address))
    r = steady["resolved"]
    assert r["forcing_cycles"] == 2 and r["mesh_wave"]["mesh_cycles"] == 5
    assert r["period_s"] == pytest.approx(2 / 3000, rel=1e-15)
    # The transmission error's force m (j w_m)^2 E_j at the order j p = 5 of w / q.
    [(order, amplitude, phase)] = r["harmonics"]
    assert order == 5
    assert amplitude == pytest.approx(r["mass_kg"] * (2 * math.pi * 7500) ** 2 * 1e-6, rel=1e-12)
    assert phase == pytest.approx(0.4, abs=1e-15)
    assert steady["converged"] and steady["floquet_multipliers"]
    assert steady["status"] != "non_impact"


def test_an_incommensurate_pair_is_refused_with_the_reason(cli, server):
    result = cli("steady", "--frequency-hz", "1000", "--mesh-frequency-hz", "1414.2135623731",
                 *WAVE, server=server.address)
    assert result.returncode != 0
    assert "model.gear_pair.mesh_cycle.mesh_frequency_hz" in result.stderr
    assert "never repeats" in result.stderr


def test_the_python_client_takes_the_same_inputs(cli, server):
    inputs = dict(frequency_hz=2000.0, mesh_frequency_hz=4000.0, load_ratio=0.5,
                  single_tooth_stiffness=0.8e8, double_tooth_stiffness=1.2e8,
                  contact_ratio=1.6, mesh_phase_rad=0.3)
    with Client(server.address) as client:
        steady = client.steady(**inputs)
        with pytest.raises(GearRattleError) as error:
            client.steady(**dict(inputs, contact_ratio=2.5))
    assert "model.gear_pair.mesh_cycle.contact_ratio" in str(error.value)
    [line] = json_lines(cli("steady", "--json", "--frequency-hz", "2000", "--mesh-frequency-hz",
                            "4000", "--load-ratio", "0.5", *WAVE, "--mesh-phase-rad", "0.3",
                            server=server.address))
    assert steady["cache_key"] == line["cache_key"]
    assert steady["strobe_x_m"] == line["strobe_x_m"]


def test_the_mesh_figures_are_drawn_through_the_service(server, tmp_path):
    """python -m gearrattle.mesh_figures: every PNG of docs/mesh-stiffness.md, and the
    primary tongue where the theory puts it."""
    import subprocess
    import sys
    run = subprocess.run([sys.executable, "-m", "gearrattle.mesh_figures", "--address",
                          server.address, "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr
    for name in ("stiffness_under_history", "tongues", "paper_thresholds"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000, name
    summary = json.loads((tmp_path / "summary.json").read_text())
    bands = summary["tongues"]["unstable_bands_over_fn"]
    # The primary tongue of Meissner's equation straddles 2 f_n (the wave's depth moves
    # its centre by a few per cent at most; the grid is 1/60 f_n).
    assert any(low < 2.0 < high for low, high in bands), bands
    assert summary["tongues"]["largest_multiplier"] > 1.0
