"""Protobuf answers as numpy columns and arrays (the flat result dicts are
gearrattle.flat_json's)."""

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


def collect_sweep(points):
    """Sweep points (dicts, any order) -> one dict of numpy arrays ordered by index.

    Numbers become float/int arrays, statuses and other text become arrays of str; the
    per-point "params" dicts and the list-valued keys are left out. Invalid points (the
    server rejected their inputs) keep their place with NaN metrics and an empty status,
    so that array positions stay the grid's ("valid" says which they are).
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
