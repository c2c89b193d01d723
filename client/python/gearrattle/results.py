"""Protobuf answers as plain Python: dicts with the CLI's JSON keys, numpy arrays."""

import numpy as np

from gearrattle._stubs import pb

# The columns of `gearrattle simulate` CSV output, in its order.
SAMPLE_COLUMNS = ("t_s", "x_m", "v_m_s", "a_m_s2", "damping_force_n", "stiffness_force_n",
                  "region")


def enum_name(enum_type, value, prefix):
    """IMPACT_STATUS_DOUBLE_SIDED -> 'double_sided', as the CLI prints it."""
    name = enum_type.Name(value)
    return name[len(prefix):].lower() if name.startswith(prefix) else name.lower()


def sample_columns(samples):
    """SampleColumns -> {column: numpy array}; region as int8, the rest float64."""
    columns = {name: np.asarray(getattr(samples, name), dtype=np.float64)
               for name in SAMPLE_COLUMNS if name != "region"}
    columns["region"] = np.asarray(samples.region, dtype=np.int8)
    return columns


def concatenated_columns(chunks):
    """One {column: array} from a list of them (empty arrays when there is none)."""
    if not chunks:
        return {name: np.empty(0, dtype=np.int8 if name == "region" else np.float64)
                for name in SAMPLE_COLUMNS}
    return {name: np.concatenate([chunk[name] for chunk in chunks]) for name in SAMPLE_COLUMNS}


def events_list(events):
    return [{"t_s": e.t_s,
             "side": enum_name(pb.ContactSide, e.side, "CONTACT_SIDE_"),
             "transition": "enter" if e.enter else "leave",
             "v_m_s": e.v_m_s} for e in events]


def envelope_arrays(extrema):
    """Repeated Extremum -> {'t_s', 'value', 'is_maximum'} arrays, in time order."""
    return {"t_s": np.asarray([e.t_s for e in extrema], dtype=np.float64),
            "value": np.asarray([e.value for e in extrema], dtype=np.float64),
            "is_maximum": np.asarray([e.is_maximum for e in extrema], dtype=bool)}


def orbit_fields(outcome, periods_to_converge, multiplicity, points, metrics):
    """The keys `gearrattle steady --json` and each `sweep --json` line share."""
    fields = {
        "status": enum_name(pb.ImpactStatus, metrics.status, "IMPACT_STATUS_"),
        "converged": outcome == pb.STEADY_OUTCOME_CONVERGED,
        "outcome": enum_name(pb.SteadyOutcome, outcome, "STEADY_OUTCOME_"),
        "periods_to_converge": periods_to_converge,
        "multiplicity": multiplicity,
        "x_max_m": metrics.x_max_m,
        "x_min_m": metrics.x_min_m,
        "a_max_m_s2": metrics.a_max_m_s2,
        "a_min_m_s2": metrics.a_min_m_s2,
        "x_rms_m": metrics.x_rms_m,
        "a_rms_m_s2": metrics.a_rms_m_s2,
        "entries_driving": metrics.entries_driving,
        "entries_driven": metrics.entries_driven,
        "fraction_driving_contact": metrics.fraction_driving_contact,
        "fraction_free_flight": metrics.fraction_free_flight,
        "fraction_driven_contact": metrics.fraction_driven_contact,
        "peak_damping_force_n": metrics.peak_damping_force_n,
        "peak_stiffness_force_n": metrics.peak_stiffness_force_n,
        "impact_velocities_driving_m_s": np.asarray(metrics.impact_velocities_driving_m_s,
                                                    dtype=np.float64),
        "impact_velocities_driven_m_s": np.asarray(metrics.impact_velocities_driven_m_s,
                                                   dtype=np.float64),
        "orbit_duration_s": metrics.duration_s,
        "strobe_x_m": points[-1].x_m if len(points) else None,
        "strobe_v_m_s": points[-1].v_m_s if len(points) else None,
        "strobe_cycle_x_m": [p.x_m for p in points],
        "strobe_cycle_v_m_s": [p.v_m_s for p in points],
    }
    return fields


def resolved_model(model):
    """ResolvedModel -> the "resolved" object of the CLI's JSON."""
    return {
        "mass_kg": model.mass_kg,
        "half_backlash_m": model.half_backlash_m,
        "stiffness_n_per_m": model.stiffness_n_per_m,
        "damping_n_s_per_m": model.damping_n_s_per_m,
        "mean_force_n": model.mean_force_n,
        "force_amplitude_n": model.force_amplitude_n,
        "omega_rad_s": model.omega_rad_s,
        "phase_rad": model.phase_rad,
        "damping": "linear" if model.damping == pb.DAMPING_LAW_LINEAR else "nonlinear",
        "natural_frequency_rad_s": model.natural_frequency_rad_s,
        "period_s": model.period_s,
        "load_ratio": model.load_ratio,
        "linear_amplification": model.linear_amplification,
        "pinion_base_radius_m": model.pinion_base_radius_m,
        "gear_base_radius_m": model.gear_base_radius_m,
        "x0_m": model.initial_state.x_m,
        "v0_m_s": model.initial_state.v_m_s,
        "solver": "cvode" if model.solver == pb.SOLVER_KIND_CVODE else "exact",
    }


def statistics(stats):
    return {"segments": stats.segments, "steps": stats.steps,
            "rhs_evaluations": stats.rhs_evaluations, "root_returns": stats.root_returns}


def collect_sweep(points):
    """Sweep points (dicts, any order) -> one dict of numpy arrays ordered by index.

    Numbers become float/int arrays, statuses and other text become arrays of str; the
    per-point "params" dicts and the list-valued keys are left out. Invalid points (the
    server rejected their inputs) keep their place with NaN metrics and status "invalid",
    so that array positions stay the grid's.
    """
    ordered = sorted(points, key=lambda point: point["index"])
    if not ordered:
        return {}
    keys = [key for key, value in ordered[0].items()
            if not isinstance(value, (dict, list, np.ndarray))]
    for point in ordered:
        keys += [key for key, value in point.items() if key not in keys and
                 not isinstance(value, (dict, list, np.ndarray))]
    arrays = {}
    for key in keys:
        values = [point.get(key) for point in ordered]
        present = [value for value in values if value is not None]
        if all(isinstance(value, bool) for value in present):
            arrays[key] = np.asarray([bool(value) for value in values])
        elif all(isinstance(value, (int, float)) for value in present):
            arrays[key] = np.asarray([np.nan if value is None else value for value in values],
                                     dtype=np.float64 if any(isinstance(v, float) or v is None
                                                             for v in values) else np.int64)
        else:
            arrays[key] = np.asarray(["" if value is None else str(value) for value in values])
    return arrays
