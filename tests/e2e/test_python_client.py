"""The Python client against a running server: $GEARRATTLE_SERVER is its address and
PYTHONPATH holds the generated stubs (<build>/python) and client/python.

Outside CTest the test skips when $GEARRATTLE_SERVER is unset. CTest runs it through
run_with_server.py, which starts a server and sets GEARRATTLE_E2E_REQUIRE_SERVER=1: a
missing server is then a failure, never a silent skip.
"""

import os
import subprocess
import sys

import pytest

ADDRESS = os.environ.get("GEARRATTLE_SERVER")
if not ADDRESS:
    if os.environ.get("GEARRATTLE_E2E_REQUIRE_SERVER") == "1":
        raise RuntimeError("GEARRATTLE_SERVER is not set but a server is required")
    pytest.skip("GEARRATTLE_SERVER is not set: no server to test the Python client against",
                allow_module_level=True)

np = pytest.importorskip("numpy")
gearrattle_client = pytest.importorskip("gearrattle_client")

PLOT_SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "client", "python",
                           "plot_orbit.py")


@pytest.fixture(scope="module")
def client():
    with gearrattle_client.Client(ADDRESS) as connection:
        yield connection


def test_steady_state_returns_the_paper_status(client):
    result = client.steady_state(damping="nonlinear", load_ratio=0.5)
    assert result["status"] == "double_sided"
    assert result["converged"] is True
    assert result["x_max_m"] > result["half_backlash_m"] > 0
    assert isinstance(result["cache_hit"], bool)


def test_steady_state_orbit_comes_as_numpy_arrays(client):
    result = client.steady_state(include_orbit=True, load_ratio=2.0, damping="linear")
    assert result["status"] == "non_impact"
    orbit = result["orbit"]
    assert isinstance(orbit["x_m"], np.ndarray)
    assert orbit["x_m"].shape == orbit["t_s"].shape
    assert orbit["t_s"][-1] == pytest.approx(result["multiplicity"] * result["period_s"])


def test_simulate_returns_numpy_columns(client):
    run = client.simulate(0.05, sample_dt_s=1e-4, load_ratio=0.5)
    assert run["summary"]["outcome"] == "completed"
    for name in ("t_s", "x_m", "v_m_s", "a_m_s2", "damping_force_n", "stiffness_force_n"):
        assert isinstance(run[name], np.ndarray) and run[name].dtype == np.float64
        assert run[name].shape == (501,)
    assert set(np.unique(run["region"])) <= {-1, 0, 1}
    assert np.all(np.diff(run["t_s"]) > 0)
    assert run["events"], "alpha = 0.5 rattles"


def test_invalid_input_raises_with_the_field_violation(client):
    with pytest.raises(gearrattle_client.GearRattleError) as error:
        client.steady_state(mesh_stiffness=-1.0)
    assert error.value.code.name == "INVALID_ARGUMENT"
    assert any("mesh_stiffness" in field for field, _ in error.value.violations)


def test_plot_orbit_writes_a_png(tmp_path):
    output = tmp_path / "orbit.png"
    subprocess.run([sys.executable, PLOT_SCRIPT, "--server", ADDRESS, "--samples-per-period",
                    "1024", "--output", str(output)], check=True, timeout=120)
    assert output.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
