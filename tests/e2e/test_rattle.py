"""End-to-end: the rattle contract of the CLI (--harmonic, --free-flight-damping, the
loose-gear flags, the rattle keys of steady --json, gearbox --file --json) and of the
Python client, against a real server.

The numbers checked are physical: the energy balance of a periodic orbit, the paper's
path kept bit for bit through an order-1 harmonic, the rigid-tooth onset of a loose gear,
totals that add up the gears; the CLI and the Python client print the same doubles.
"""

import json
import math
from pathlib import Path

import pytest

from gearrattle import Client, GearRattleError

ROOT = Path(__file__).resolve().parents[2]
GEARBOX = ROOT / "examples" / "gearbox" / "idle_5speed.json"
RATTLE_KEYS = ("impact_rate_driving_hz", "impact_rate_driven_hz", "impact_velocity_rms_m_s",
               "impact_velocity_max_m_s", "impact_energy_rate_w", "input_power_w",
               "dissipated_power_w", "rattle_index")
LOOSE = ["--shaft-speed-rpm", "800", "--drag-torque", "0.05", "--damping-ratio", "0.2"]


def json_lines(result):
    assert result.returncode == 0, result.stderr
    return [json.loads(line) for line in result.stdout.splitlines()]


def test_steady_json_has_the_rattle_keys_and_balances_its_energy(cli, server):
    [steady] = json_lines(cli("steady", "--json", "--harmonic", "2:300:0.5", "--harmonic",
                              "3:100:1", server=server.address))
    for key in RATTLE_KEYS:
        assert isinstance(steady[key], float), key
    assert steady["converged"] and steady["status"] == "double_sided"
    # Exact integrals over a periodic orbit: equal to round-off (rattle_test measures
    # ~3e-15 relative on impacting orbits; 1e-12 leaves room for the printing round trip).
    assert steady["input_power_w"] == pytest.approx(steady["dissipated_power_w"], rel=1e-12)
    assert steady["rattle_index"] == pytest.approx(
        10 * math.log10(1 + steady["impact_energy_rate_w"] / 1e-12), rel=1e-15)
    # A repeated message prints as lists of its fields in field order: [order, amplitude, phase].
    assert [h[0] for h in steady["resolved"]["harmonics"]] == [2, 3]
    assert steady["params"]["harmonic"][0] == {"order": 2, "amplitude": 300.0, "phase_rad": 0.5}


def test_an_order_one_harmonic_is_the_papers_run_bit_for_bit(cli, server):
    [paper] = json_lines(cli("steady", "--json", "--load-ratio", "0.5", server=server.address))
    [harmonic] = json_lines(cli("steady", "--json", "--harmonic", "1:1200:0",
                                server=server.address))
    assert harmonic["cache_key"] == paper["cache_key"]  # the same resolved model
    for key in ("strobe_x_m", "strobe_v_m_s", "x_max_m", "x_min_m") + RATTLE_KEYS:
        assert harmonic[key] == paper[key], key


def test_free_flight_damping_moves_gsnd_towards_gsld(cli, server):
    def x_min(*args):
        [steady] = json_lines(cli("steady", "--json", "--load-ratio", "0.996", *args,
                                  server=server.address))
        return steady["x_min_m"], steady["resolved"]["free_flight_damping_n_s_per_m"]
    gsnd, c0 = x_min()
    gsld, c_m = x_min("--damping", "linear")
    assert c0 == 0.0 and c_m > 0
    spelled, _ = x_min("--free-flight-damping", repr(c_m))
    assert spelled == gsld  # GSND with c_f = c_m is GSLD, bit for bit
    half, c_half = x_min("--free-flight-damping", repr(c_m / 2))
    assert c_half == c_m / 2
    assert min(gsnd, gsld) < half < max(gsnd, gsld)


def test_a_loose_gear_rattles_above_the_rigid_tooth_onset_only(cli, server):
    # Default pair: J_g (R_p / R_g) A = T_drag at A = 564.4 rad/s^2 for 0.05 N m.
    def steady(acceleration):
        [result] = json_lines(cli("steady", "--json", *LOOSE, "--acceleration-harmonic",
                                  f"1:{acceleration}:0", server=server.address))
        return result
    held, rattling = steady(540), steady(600)
    assert held["status"] == "non_impact" and held["rattle_index"] == 0.0
    assert rattling["status"] != "non_impact" and rattling["rattle_index"] > 60
    resolved = rattling["resolved"]
    # F_m = T_drag / R_g and F_1 = m R_p A (rattle_test checks the same to 1e-14).
    assert resolved["mean_force_n"] == pytest.approx(0.05 / resolved["gear_base_radius_m"],
                                                     rel=1e-14)
    assert rattling["params"]["firing_order"] == 2.0  # the server's loose-gear defaults


def test_gearbox_json_streams_every_gear_then_totals_that_add_up(cli, server):
    lines = json_lines(cli("gearbox", "--file", GEARBOX, "--json", server=server.address))
    gears, total = lines[:-1], lines[-1]
    assert total["total"] is True
    names = json.loads(GEARBOX.read_text())["gears"]
    assert sorted(g["name"] for g in gears) == sorted(g["name"] for g in names)
    assert all(not g.get("total") for g in gears)
    for gear in gears:
        for key in RATTLE_KEYS:
            assert key in gear, (gear["name"], key)
        assert gear["params"]["shaft_speed_rpm"] == 800.0  # "common" reached every gear
    included = [g for g in gears if g["outcome"] in ("converged", "not_converged")]
    assert total["gears"] == len(gears) and total["included"] == len(included)
    assert total["converged"] == sum(g["converged"] for g in gears)
    energy = sum(g["impact_energy_rate_w"] for g in included)
    assert total["impact_energy_rate_w"] == pytest.approx(energy, rel=1e-14)  # order of sums
    loudest = max(included, key=lambda g: g["impact_energy_rate_w"])
    assert total["loudest_gear"] == loudest["name"]
    assert total["rattle_index"] == pytest.approx(10 * math.log10(1 + energy / 1e-12), rel=1e-14)
    # A gear's own key wins over the common one.
    first = next(g for g in gears if g["name"] == "1st")
    assert first["params"]["drag_torque"] == 0.10


def test_python_gearbox_gives_the_clis_bits(cli, server):
    lines = json_lines(cli("gearbox", "--file", GEARBOX, "--json", server=server.address))
    by_name = {g["name"]: g for g in lines[:-1]}
    with Client(server.address) as client:
        results = list(client.gearbox_file(str(GEARBOX)))
    assert results[-1]["total"] is True
    for gear in results[:-1]:
        for key in RATTLE_KEYS + ("strobe_x_m", "cache_key"):
            assert gear[key] == by_name[gear["name"]][key], (gear["name"], key)
    assert results[-1]["rattle_index"] == lines[-1]["rattle_index"]


def test_bad_rattle_inputs_name_the_flag_or_field(cli, server, tmp_path):
    result = cli("steady", "--harmonic", "2:abc:0", server=server.address)
    assert result.returncode == 2 and "--harmonic" in result.stderr
    result = cli("steady", "--harmonic", "1:100:0", "--load-ratio", "0.5", server=server.address)
    assert result.returncode == 3 and "model.loading.harmonics[0].order" in result.stderr
    result = cli("steady", *LOOSE, server=server.address)  # no acceleration harmonic
    assert result.returncode == 3
    assert "model.loading.loose_gear.acceleration_harmonics" in result.stderr
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({"gears": [{"name": "a", "max_periods": 10}]}))
    result = cli("gearbox", "--file", bad, server=server.address)
    assert result.returncode == 2 and "common" in result.stderr
    with Client(server.address) as client, pytest.raises(GearRattleError) as error:
        list(client.gearbox([{"name": "x"}, {"name": "x"}]))
    assert "gears[1].name" in str(error.value)


def test_a_rattle_map_sweeps_shaft_speed_and_excitation_scale(cli, server):
    lines = json_lines(cli("sweep", "--param", "shaft_speed_rpm", "--values", "800,1600",
                           "--outer-param", "excitation_scale", "--outer-values", "0.5,2",
                           *LOOSE, "--acceleration-harmonic", "1:600:0", "--json",
                           server=server.address))
    assert len(lines) == 4
    index = {(p["shaft_speed_rpm"], p["excitation_scale"]): p["rattle_index"] for p in lines}
    assert index[(800.0, 0.5)] == 0.0 and index[(1600.0, 0.5)] == 0.0  # below the onset
    assert index[(800.0, 2.0)] > 60 and index[(1600.0, 2.0)] > 60


def test_the_rattle_figures_are_drawn_through_the_service(server, tmp_path):
    """python -m gearrattle.rattle_figures: every PNG of docs/rattle.md, and the map's
    first impacting scale within one grid step above the rigid-tooth onset."""
    import subprocess
    import sys
    out = tmp_path / "rattle"
    run = subprocess.run([sys.executable, "-m", "gearrattle.rattle_figures", "--address",
                          server.address, "--out", str(out), "--gearbox", str(GEARBOX)],
                         capture_output=True, text=True, timeout=280)
    assert run.returncode == 0, run.stderr
    for name in ("loose_gear_three_harmonics", "rattle_map", "gearbox_bars"):
        assert (out / f"{name}.png").stat().st_size > 10_000, name
    summary = json.loads((out / "summary.json").read_text())
    history = summary["time_history"]
    assert history["input_power_w"] == pytest.approx(history["dissipated_power_w"], rel=1e-12)
    step = 1.95 / 26  # the map's excitation-scale grid step
    for first, onset in zip(summary["rattle_map"]["first_impacting_scale"],
                            summary["rattle_map"]["onset_scale"]):
        assert onset <= first + 1e-12 <= onset + step + 1e-12


AVERAGED_KEYS = ("impact_rate_driving_hz", "impact_rate_driven_hz", "impact_velocity_rms_m_s",
                 "impact_energy_rate_w", "input_power_w", "dissipated_power_w", "rattle_index")


def test_motion_that_never_settles_is_averaged_with_uncertainties_in_both_clients(cli, server):
    # 1 kHz, alpha 0.3, GSND: chaotic (docs/rattle.md, "Averaged metrics").
    args = ("steady", "--json", "--frequency-hz", "1000", "--load-ratio", "0.3",
            "--average-periods", "200")
    [steady] = json_lines(cli(*args, server=server.address))
    assert steady["outcome"] == "not_converged" and steady["metrics_basis"] == "averaged"
    assert steady["averaged_periods"] == 200
    for key in AVERAGED_KEYS:
        assert steady[key + "_uncertainty"] > 0, key
    with Client(server.address) as client:
        again = client.steady(frequency_hz=1000, load_ratio=0.3, average_periods=200)
    assert again["cache_hit"]  # the same request, the same key
    assert [again[k] for k in AVERAGED_KEYS] == [steady[k] for k in AVERAGED_KEYS]
    # A periodic orbit keeps its exact metrics unless averaging is asked for.
    [periodic] = json_lines(cli("steady", "--json", server=server.address))
    assert periodic["metrics_basis"] == "periodic"
    assert periodic["impact_energy_rate_w_uncertainty"] == 0.0
    [forced] = json_lines(cli("steady", "--json", "--metrics-basis", "averaged",
                              "--average-periods", "40", server=server.address))
    assert forced["metrics_basis"] == "averaged" and forced["averaged_periods"] == 40
    assert forced["impact_energy_rate_w"] == pytest.approx(periodic["impact_energy_rate_w"], rel=1e-9)


def test_the_gearbox_total_carries_the_averaged_gears_uncertainty(cli, server):
    lines = json_lines(cli("gearbox", "--file", GEARBOX, "--json", server=server.address))
    total = lines[-1]
    averaged = [g for g in lines[:-1] if g.get("metrics_basis") == "averaged"]
    assert total["averaged"] == len(averaged) > 0
    assert total["metrics_basis"] == "averaged"
    assert total["impact_energy_rate_w_uncertainty"] == pytest.approx(
        math.sqrt(sum(g["impact_energy_rate_w_uncertainty"] ** 2 for g in averaged)), rel=1e-12)


def test_spectrum_of_a_periodic_orbit_and_of_chaos_in_both_clients(cli, server):
    result = cli("spectrum", "--json", "--max-order", "8", server=server.address)
    [periodic] = json_lines(result)
    assert periodic["basis"] == "orders" and periodic["outcome"] == "converged"
    assert periodic["order"] == [float(m) for m in range(9)]
    assert periodic["mesh_force_n"][0] == pytest.approx(600.0, rel=1e-9)  # the mean load
    with Client(server.address) as client:
        again = client.spectrum(max_order=8)
        chaotic = client.spectrum(frequency_hz=1000, load_ratio=0.3, max_order=4,
                                  spectrum_periods=64, segment_periods=8)
    assert list(again["acceleration_m_s2"]) == periodic["acceleration_m_s2"]
    assert chaotic["basis"] == "welch" and chaotic["window"].startswith("hann")
    assert chaotic["resolution_hz"] == pytest.approx(1000.0 / 8)
    assert chaotic["segments"] == 15 and len(chaotic["order"]) == 4 * 8 + 1
    refused = cli("spectrum", "--max-order", "1000", server=server.address)
    assert refused.returncode == 3 and "spectrum.max_order" in refused.stderr


def test_a_run_up_streams_through_both_clients(cli, server):
    result = cli("simulate", "--frequency-hz", "1000", "--ramp-to-frequency-hz", "1200",
                 "--t-end", "0.01", "--sample-dt", "1e-4", server=server.address)
    assert result.returncode == 0, result.stderr
    rows = result.stdout.splitlines()[1:]
    assert len(rows) == 101
    with Client(server.address) as client:
        run = client.simulate(0.01, sample_dt=1e-4, frequency_hz=1000, ramp_to_frequency_hz=1200)
    assert run["summary"]["message"].startswith("run-up by CVODE")
    assert [float(r.split(",")[1]) for r in rows] == list(run["x_m"])
    refused = cli("simulate", "--ramp-to-frequency-hz", "-1", "--t-end", "0.01",
                  "--sample-dt", "1e-3", server=server.address)
    assert refused.returncode == 3 and "ramp_to_frequency_hz" in refused.stderr
