"""The numbers behind the paper's figures, asked of a running server through Client.

Everything not given is the server's default: the paper's Table 1 plus our module 2 mm,
zeta 0.05 and 20 Hz (docs/model.md). What the paper does not state about figs. 11-14 we
choose here, each choice named (docs/validation.md lists them):

- figs. 12-14 sweep one input at alpha = 0.5 (F_p = F_m / alpha follows F_m in fig. 12),
  the double-sided case of figs. 4-6, over ranges around the paper's values;
- fig. 11's alpha grid is dense (step 1e-4) from 0.99 to 1.0 where the status changes.
"""

import concurrent.futures

import numpy as np

from gearrattle.results import SAMPLE_COLUMNS

LAWS = (("nonlinear", "GSND"), ("linear", "GSLD"))
MEAN_FORCE_N = 600.0
# One steady period per case; 8192 samples per 50 ms period is a sample every 6.1 us,
# about 26 per contact oscillation (w_n = 6252 Hz), enough to draw the bounce trains.
ORBIT_SAMPLES_PER_PERIOD = 8192
# The paper's cases are period-1 orbits; a period-k search up to 4 keeps the orbit within
# the server's sample limit (max_multiplicity * samples_per_period + 1).
ORBIT_MAX_MULTIPLICITY = 4
ORBIT_CASES = ((0.5, 4, 5, 6), (0.996, 7, 8, 9), (2.0, 10, None, None))
THRESHOLD_FREQUENCIES_HZ = (5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0)
# Bisection to 1e-9 in alpha: finer than the paper's four digits by five orders.
THRESHOLD_TOLERANCE = 1e-9


def load_ratio_grid():
    """0.3 to 1.05: step 0.005 up to 0.98, 5e-4 to 0.99, 1e-4 from 0.99 to 1.0 (where the
    status changes), then 0.0025."""
    parts = [np.arange(0.30, 0.98, 0.005), np.arange(0.98, 0.99, 0.0005),
             np.linspace(0.99, 1.0, 101), np.arange(1.0025, 1.0500001, 0.0025)]
    # Rounded, then deduplicated: np.arange may end a hair short of its stop and round onto
    # the next part's first point.
    return [float(v) for v in np.unique(np.round(np.concatenate(parts), 10))]


SWEEPS = {
    # figure: (file stem, server parameter (SI, as the axis shows it), values, axis label)
    11: ("fig11_load_ratio", "load_ratio", load_ratio_grid(), "load ratio alpha = F_m / F_p"),
    12: ("fig12_mean_force", "mean_force_n", [float(v) for v in np.linspace(100, 2000, 96)],
         "mean load F_m (N)"),
    13: ("fig13_mesh_stiffness", "mesh_stiffness_n_per_m",
         [float(v) for v in np.linspace(2e7, 5e8, 97)], "mesh stiffness k_m (N/m)"),
    14: ("fig14_damping_ratio", "damping_ratio", [float(v) for v in np.linspace(0.01, 0.2, 96)],
         "damping ratio zeta"),
}
SWEEP_BASE_LOAD_RATIO = 0.5
SWEEP_COLUMNS = ("status", "x_max_m", "x_min_m", "a_max_m_s2", "a_min_m_s2", "entries_driving",
                 "entries_driven", "fraction_free_flight", "peak_damping_force_n",
                 "periods_to_converge", "multiplicity", "converged")


def orbit_table(client, load_ratio):
    """One steady period of both laws: the simulate CSV columns plus damping, and the
    steady results by law."""
    table, steadies = {}, {}
    for law, _ in LAWS:
        result = client.steady(include_orbit=True, samples_per_period=ORBIT_SAMPLES_PER_PERIOD,
                               max_multiplicity=ORBIT_MAX_MULTIPLICITY,
                               damping=law, load_ratio=load_ratio, mean_force=MEAN_FORCE_N)
        steadies[law] = result
        orbit = result["orbit"]
        table.setdefault("damping", []).extend([law] * len(orbit["t_s"]))
        for name in SAMPLE_COLUMNS:
            table.setdefault(name, []).extend(orbit[name].tolist())
    return table, steadies


def envelope_table(steadies):
    """The local extrema of x and a over the steady period, by law (figs. 5 and 8)."""
    table = {"damping": [], "quantity": [], "t_s": [], "value": [], "is_maximum": []}
    for law, _ in LAWS:
        for quantity, key in (("x_m", "x_envelope"), ("a_m_s2", "a_envelope")):
            envelope = steadies[law][key]
            count = len(envelope["t_s"])
            table["damping"] += [law] * count
            table["quantity"] += [quantity] * count
            table["t_s"] += envelope["t_s"].tolist()
            table["value"] += envelope["value"].tolist()
            table["is_maximum"] += envelope["is_maximum"].tolist()
    return table


def sweep_table(client, parameter, values, **inputs):
    """Steady states of both laws over one axis, with the metrics the figures draw."""
    inputs.setdefault("load_ratio", SWEEP_BASE_LOAD_RATIO)
    if parameter == "load_ratio":
        inputs.pop("load_ratio")
    table = {"damping": [], parameter: []}
    for law, _ in LAWS:
        arrays = client.sweep_arrays(parameter, values=values, damping=law,
                                     mean_force=MEAN_FORCE_N if parameter != "mean_force_n"
                                     else None, **inputs)
        table["damping"] += [law] * len(arrays["value"])
        table[parameter] += arrays["value"].tolist()
        for name in SWEEP_COLUMNS:
            table.setdefault(name, []).extend(arrays[name].tolist())
    return table


def _bisect(predicate, low, high, tolerance):
    """A bracket [low, high] no wider than tolerance with predicate(low) false and
    predicate(high) true, given such ends."""
    while high - low > tolerance:
        middle = 0.5 * (low + high)
        if predicate(middle):
            high = middle
        else:
            low = middle
    return low, high


class _NotPeriodic(Exception):
    """A probe whose steady state did not converge: its status says nothing."""

    def __init__(self, alpha):
        super().__init__(f"no periodic steady state at alpha = {alpha:.6g}")
        self.alpha = alpha


def thresholds(client, law, frequency_hz, tolerance=THRESHOLD_TOLERANCE):
    """The two status thresholds in alpha at one frequency, by bisection on SteadyState:
    double-sided -> single-sided, and single-sided -> non-impact; with H(r).

    A threshold is claimed only when every probe of its bisection converged to a periodic
    orbit: the status of a response that did not settle (chaotic or of a period beyond
    max_multiplicity, as at 1000 Hz below alpha 0.86) depends on where the run stopped,
    and a bisection through such points would return an arbitrary one of many status
    changes. Such a threshold is NaN, with the probe that met it in the note column."""

    def steady(alpha):
        return client.steady(damping=law, load_ratio=alpha, mean_force=MEAN_FORCE_N,
                             frequency_hz=frequency_hz)

    def status(alpha):
        point = steady(alpha)
        if not point["converged"]:
            raise _NotPeriodic(alpha)
        return point["status"]

    low_point, high_point = steady(0.3), steady(4.0)
    amplification = high_point["resolved"]["linear_amplification"]
    row = {"damping": law, "frequency_hz": frequency_hz, "linear_amplification": amplification,
           "alpha_double_to_single": float("nan"), "alpha_single_to_non_impact": float("nan"),
           "note": ""}
    if low_point["status"] != "double_sided" or high_point["status"] != "non_impact":
        row["note"] = "the bracket [0.3, 4] does not hold"
        return row
    try:
        low, high = _bisect(lambda a: status(a) != "double_sided", 0.3, 4.0, tolerance)
        row["alpha_double_to_single"] = 0.5 * (low + high)
    except _NotPeriodic as missing:
        row["note"] = f"double_to_single: {missing}"
        # The non-impact bisection then needs another start below its threshold: alpha = 1
        # (the force just reaches zero once a period) when that orbit is periodic and
        # impacting, else the bracket's low end.
        at_one = steady(1.0)
        high = 1.0 if at_one["converged"] and at_one["status"] != "non_impact" else 0.3
    try:
        low, high = _bisect(lambda a: status(a) == "non_impact", high, 4.0, tolerance)
        row["alpha_single_to_non_impact"] = 0.5 * (low + high)
    except _NotPeriodic as missing:
        row["note"] = (row["note"] + "; " if row["note"] else "") + f"single_to_non_impact: {missing}"
    return row


def threshold_table(client, frequencies=THRESHOLD_FREQUENCIES_HZ, parallel_calls=4):
    """thresholds() for both laws at every frequency. The bisections run side by side
    (a few calls in flight keep the server's workers busy; each bisection is sequential)."""
    jobs = [(law, f) for f in frequencies for law, _ in LAWS]
    with concurrent.futures.ThreadPoolExecutor(max_workers=parallel_calls) as pool:
        rows = list(pool.map(lambda job: thresholds(client, *job), jobs))
    return {key: [row[key] for row in rows] for key in rows[0]}


def case_summary(steadies_by_alpha):
    """The six paper cases as rows: law, alpha, status, extremes, entries, contact times."""
    rows = {"damping": [], "load_ratio": [], "status": [], "x_max_m": [], "x_min_m": [],
            "a_max_m_s2": [], "a_min_m_s2": [], "entries_driving": [], "entries_driven": [],
            "fraction_free_flight": [], "peak_damping_force_n": [],
            "peak_stiffness_force_n": []}
    for alpha, steadies in steadies_by_alpha.items():
        for law, _ in LAWS:
            result = steadies[law]
            rows["damping"].append(law)
            rows["load_ratio"].append(alpha)
            for key in list(rows)[2:]:
                rows[key].append(result[key])
    return rows
