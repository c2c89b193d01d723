"""The paper's figures, reproduced through a running server: `python -m gearrattle.reproduce`
is run once (module fixture) against $GEARRATTLE_SERVER, and the tests read the CSVs
behind the figures, not the pixels.

The sweeps are the full-resolution ones that docs/figures shows (fig. 11: 277 alpha
points per law; figs. 12-14: about 96): the whole reproduction takes about 15 s on the
CI machine, so no coarser test mode is needed. Claims tested (../shared MODEL.md, "What
the paper reports"; verdicts in docs/validation.md, section 4):
1. alpha = 2: GSND and GSLD identical (to rounding);  2. alpha 0.5, 0.996: GSND has the larger DTE
and acceleration amplitude, more impacts, more time out of contact;  3. GSND's damping
force is zero inside the backlash and peaks higher;  4. the status thresholds;  5. the
trends in alpha, F_m, k_m and zeta (with the k_m acceleration trend that differs).
"""

import os
import subprocess
import sys

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from server_process import required_server_address  # noqa: E402

ADDRESS = required_server_address("reproduce the paper against")

import numpy as np  # noqa: E402

from gearrattle.reproduce import paper  # noqa: E402
from gearrattle.reproduce.csv_tables import read_columns  # noqa: E402

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
FIGURE_STEMS = ["fig04_orbit_alpha_0.5", "fig05_envelope_alpha_0.5", "fig06_forces_alpha_0.5",
                "fig07_orbit_alpha_0.996", "fig08_envelope_alpha_0.996",
                "fig09_forces_alpha_0.996", "fig10_orbit_alpha_2", "fig11_load_ratio",
                "fig12_mean_force", "fig13_mesh_stiffness", "fig14_damping_ratio",
                "thresholds_frequency"]


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduction")
    completed = subprocess.run(
        [sys.executable, "-m", "gearrattle.reproduce", "--address", ADDRESS, "--out", str(out)],
        capture_output=True, text=True, timeout=600)
    assert completed.returncode == 0, completed.stderr
    return out / "figures"


# w_n = sqrt(k_m / m_e) of the paper's gear pair (docs/model.md: k_m = 1e8 N/m, m_e =
# I_p I_g / (I_g R_p^2 + I_p R_g^2) = 0.064794 kg).
PAPER_NATURAL_FREQUENCY_RAD_S = 39285.44


def table(figures, stem):
    return read_columns(figures / f"{stem}.csv")


def by_law(columns, law):
    mask = columns["damping"] == law
    return {name: values[mask] for name, values in columns.items()}


def magnitudes(rows):
    """|x_max|, |x_min|, |a_max|, |a_min|: the paper's "max/min fall" read as the extremes
    moving towards zero (x_min and a_min are negative in the impact region)."""
    return {key: np.abs(rows[key]) for key in ("x_max_m", "x_min_m", "a_max_m_s2", "a_min_m_s2")}


def strictly_decreasing(values):
    return bool(np.all(np.diff(values) < 0))


def strictly_increasing(values):
    return bool(np.all(np.diff(values) > 0))


def test_every_figure_is_a_small_png_with_its_csv(figures):
    for stem in FIGURE_STEMS:
        png = figures / f"{stem}.png"
        data = png.read_bytes()
        assert data[:8] == PNG_SIGNATURE, stem
        assert 10_000 < len(data) < 200_000, f"{stem}: {len(data)} bytes"  # issue: < 200 KB
        assert len(next(iter(table(figures, stem).values()))) > 10, stem


def test_the_paper_cases_have_the_papers_statuses(figures):
    cases = table(figures, "paper_cases")
    statuses = {(law, alpha): status for law, alpha, status in
                zip(cases["damping"], cases["load_ratio"], cases["status"])}
    for law, _ in paper.LAWS:
        assert statuses[(law, 0.5)] == "double_sided"
        assert statuses[(law, 0.996)] == "single_sided_driving"
        assert statuses[(law, 2.0)] == "non_impact"


def test_claim1_non_impact_orbits_of_both_laws_are_identical(figures):
    orbit = table(figures, "fig10_orbit_alpha_2")
    gsnd, gsld = by_law(orbit, "nonlinear"), by_law(orbit, "linear")
    assert np.all(gsnd["region"] == 1)  # never leaves driving-side contact
    # Without free flight the two laws are one equation. Each law's orbit is the period
    # walked from its first strobe point after the start from rest, where the two laws'
    # different free flights out of rest leave an ulp of v (the next strobe points are
    # equal bit for bit: analytic_limits_test). So t, x and the stiffness force agree bit
    # for bit, v and the damping force c v to 4 ulps of their scale, and a to what such a
    # start makes of it: a transient of amplitude dv / w_n, whose acceleration is w_n dv
    # (measured: 2e-15 m/s^2, w_n times an ulp of v).
    for name in ("t_s", "x_m", "stiffness_force_n"):
        np.testing.assert_array_equal(gsnd[name], gsld[name], err_msg=name)
    ulps = 4 * np.finfo(float).eps
    v_tolerance = ulps * np.max(np.abs(gsnd["v_m_s"]))
    tolerances = {"v_m_s": v_tolerance,
                  "damping_force_n": ulps * np.max(np.abs(gsnd["damping_force_n"])),
                  "a_m_s2": PAPER_NATURAL_FREQUENCY_RAD_S * v_tolerance}
    for name, tolerance in tolerances.items():
        np.testing.assert_allclose(gsnd[name], gsld[name], rtol=0, atol=tolerance, err_msg=name)


@pytest.mark.parametrize("alpha", [0.5, 0.996])
def test_claim2_gsnd_rattles_harder_than_gsld(figures, alpha):
    cases = table(figures, "paper_cases")
    row = {law: {name: values[(cases["damping"] == law) & (cases["load_ratio"] == alpha)][0]
                 for name, values in cases.items()} for law, _ in paper.LAWS}
    gsnd, gsld = row["nonlinear"], row["linear"]
    assert gsnd["x_max_m"] - gsnd["x_min_m"] > gsld["x_max_m"] - gsld["x_min_m"]
    assert gsnd["a_max_m_s2"] - gsnd["a_min_m_s2"] > gsld["a_max_m_s2"] - gsld["a_min_m_s2"]
    assert (gsnd["entries_driving"] + gsnd["entries_driven"] >
            gsld["entries_driving"] + gsld["entries_driven"])
    assert gsnd["fraction_free_flight"] > gsld["fraction_free_flight"]


@pytest.mark.parametrize("stem", ["fig06_forces_alpha_0.5", "fig09_forces_alpha_0.996"])
def test_claim3_gsnd_damping_force_vanishes_in_the_backlash_and_peaks_higher(figures, stem):
    orbit = table(figures, stem)
    gsnd, gsld = by_law(orbit, "nonlinear"), by_law(orbit, "linear")
    free = gsnd["region"] == 0
    assert free.sum() > 10
    assert np.all(gsnd["damping_force_n"][free] == 0.0)
    assert np.any(gsld["damping_force_n"][gsld["region"] == 0] != 0.0)
    assert np.abs(gsnd["damping_force_n"]).max() > np.abs(gsld["damping_force_n"]).max()
    # The stiffness force is k_m f_k(x): zero inside the backlash for both laws.
    assert np.all(gsnd["stiffness_force_n"][free] == 0.0)


def test_claim4_thresholds_at_20_hz(figures):
    limits = table(figures, "fig11_thresholds")
    at_20 = {law: by_law(limits, law) for law, _ in paper.LAWS}
    for law in at_20:
        at_20[law] = {k: v[at_20[law]["frequency_hz"] == 20.0][0] for k, v in at_20[law].items()}
    gsnd = at_20["nonlinear"]
    # The paper prints 0.9938: four decimals, so agreement means within one unit of the last.
    assert abs(gsnd["alpha_double_to_single"] - 0.9938) < 1e-4
    # Single-sided -> non-impact at H(r), not at 1: the bisection bracket is 1e-9 wide.
    for law in at_20:
        assert abs(at_20[law]["alpha_single_to_non_impact"] -
                   at_20[law]["linear_amplification"]) < 2e-9
        assert at_20[law]["alpha_single_to_non_impact"] > 1.0
    assert at_20["linear"]["alpha_double_to_single"] < gsnd["alpha_double_to_single"]


def test_claim4_the_sweep_statuses_respect_the_thresholds(figures):
    limits = by_law(table(figures, "fig11_thresholds"), "nonlinear")
    at_20 = limits["frequency_hz"] == 20.0
    double_to_single = limits["alpha_double_to_single"][at_20][0]
    single_to_non_impact = limits["alpha_single_to_non_impact"][at_20][0]
    gsnd = by_law(table(figures, "fig11_load_ratio"), "nonlinear")
    alpha, status = gsnd["load_ratio"], gsnd["status"]
    assert np.all(status[alpha < double_to_single] == "double_sided")
    between = (alpha > double_to_single) & (alpha < single_to_non_impact)
    assert between.sum() > 50  # the dense grid puts many points in the single-sided band
    assert np.all(status[between] == "single_sided_driving")
    assert np.all(status[alpha > single_to_non_impact] == "non_impact")


def test_claim4_thresholds_move_down_with_frequency_and_follow_h_of_r(figures):
    limits = table(figures, "thresholds_frequency")
    for law, _ in paper.LAWS:
        rows = by_law(limits, law)
        order = np.argsort(rows["frequency_hz"])
        frequency = rows["frequency_hz"][order]
        double_to_single = rows["alpha_double_to_single"][order]
        # A threshold is only claimed where every probe of its bisection was periodic; up to
        # 200 Hz they all are (at 500 and 1000 Hz some probes near the transition never
        # settle), and a missing one must say which probe did not.
        claimed = np.isfinite(double_to_single)
        assert np.all(claimed[frequency <= 200.0]), law
        notes = rows["note"][order] if "note" in rows else np.asarray([""] * len(frequency))
        for note in notes[~claimed]:
            assert "no periodic steady state" in str(note), law
        assert strictly_decreasing(double_to_single[claimed])
        assert strictly_increasing(rows["alpha_single_to_non_impact"][order])
        # Bisection bracket 1e-9 wide around H(r) at every frequency.
        assert np.all(np.abs(rows["alpha_single_to_non_impact"] -
                             rows["linear_amplification"]) < 2e-9)


def test_claim5_extremes_fall_as_alpha_rises_in_the_double_sided_region(figures):
    sweep = table(figures, "fig11_load_ratio")
    for law, _ in paper.LAWS:
        rows = by_law(sweep, law)
        impact = rows["status"] == "double_sided"
        values = magnitudes({k: v[impact] for k, v in rows.items()})
        assert strictly_decreasing(values["x_max_m"]), law
        assert strictly_decreasing(values["x_min_m"]), law
        # Acceleration: strictly for GSLD throughout; for GSND up to alpha = 0.92. Above,
        # GSND's bounce trains change length from point to point and |a_min| wiggles
        # (docs/validation.md); from end to end it still falls.
        smooth = rows["load_ratio"][impact] <= 0.92 if law == "nonlinear" else slice(None)
        for key in ("a_max_m_s2", "a_min_m_s2"):
            assert strictly_decreasing(values[key][smooth]), (law, key)
            assert values[key][-1] < 0.5 * values[key][0], (law, key)


def test_gsnd_amplitude_is_at_least_gsld_in_every_impacting_sweep_point(figures):
    for stem in ("fig11_load_ratio", "fig12_mean_force", "fig13_mesh_stiffness",
                 "fig14_damping_ratio"):
        sweep = table(figures, stem)
        gsnd, gsld = by_law(sweep, "nonlinear"), by_law(sweep, "linear")
        impact = (gsnd["status"] != "non_impact") & (gsld["status"] != "non_impact")
        assert impact.sum() > 50, stem
        x_gsnd = (gsnd["x_max_m"] - gsnd["x_min_m"])[impact]
        x_gsld = (gsld["x_max_m"] - gsld["x_min_m"])[impact]
        # 1e-10 m (2e-6 b): where both orbits reach the quasi-static extreme (large F_m in
        # fig. 12) they differ only by what is left of the last contact transient, 7.9e-12 m
        # at most in our runs; the claim is about amplitudes a figure can show.
        assert np.all(x_gsnd >= x_gsld - 1e-10), stem
        a_gsnd = (gsnd["a_max_m_s2"] - gsnd["a_min_m_s2"])[impact]
        a_gsld = (gsld["a_max_m_s2"] - gsld["a_min_m_s2"])[impact]
        assert np.all(a_gsnd > a_gsld), stem


def test_claim5_extremes_grow_with_the_mean_load(figures):
    sweep = table(figures, "fig12_mean_force")
    for law, _ in paper.LAWS:
        rows = by_law(sweep, law)
        values = magnitudes(rows)
        for key, series in values.items():
            assert strictly_increasing(series), (law, key)
        # Non-linearly: the acceleration grows less over the upper half of F_m than over
        # the lower half (concave).
        middle = len(rows["mean_force_n"]) // 2
        for key in ("a_max_m_s2", "a_min_m_s2"):
            series = values[key]
            assert series[-1] - series[middle] < series[middle] - series[0], (law, key)


def test_claim5_dte_falls_and_acceleration_rises_with_mesh_stiffness(figures):
    sweep = table(figures, "fig13_mesh_stiffness")
    for law, _ in paper.LAWS:
        rows = by_law(sweep, law)
        values = magnitudes(rows)
        assert strictly_decreasing(values["x_max_m"]) and strictly_decreasing(values["x_min_m"])
        # Where we differ from the paper's fig. 13 (docs/validation.md): in m/s^2 the
        # extremes rise with k_m; in units of b w_n^2 (dimensionless time) they fall.
        assert strictly_increasing(values["a_max_m_s2"]) and strictly_increasing(
            values["a_min_m_s2"])
        assert strictly_decreasing(np.abs(rows["a_over_b_wn2_max"]))
        assert strictly_decreasing(np.abs(rows["a_over_b_wn2_min"]))


def test_claim5_extremes_fall_as_damping_rises(figures):
    sweep = table(figures, "fig14_damping_ratio")
    for law, _ in paper.LAWS:
        rows = by_law(sweep, law)
        values = magnitudes(rows)
        for key in ("a_max_m_s2", "a_min_m_s2"):
            assert strictly_decreasing(values[key]), (law, key)
        # abs(x_min) falls until it reaches the quasi-static minimum b + (F_p - F_m) / k_m
        # = 56 um (GSLD from zeta = 0.1 on); past that only the residual contact transient
        # changes it, by less than 1e-10 m (2e-6 b).
        assert np.all(np.diff(values["x_min_m"]) < 1e-10), law
        assert np.all(values["x_min_m"] >= 56e-6 - 1e-10), law
        assert values["x_min_m"][0] > values["x_min_m"][-1] + 2e-6, law
        # x_max is the quasi-static peak b + (F_m + F_p) / k_m = 68 um whatever zeta:
        # within 0.1 um (the overshoot of the driving-side bounce train stays below it).
        assert np.all(np.abs(rows["x_max_m"] - 68e-6) < 0.1e-6), law
