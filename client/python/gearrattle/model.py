"""Model inputs as keyword arguments named like the CLI's flags.

A flag's Python name is the flag without its dashes, dashes turned into underscores, in
the flag's unit: ``--load-ratio`` is ``load_ratio``, ``--half-backlash-um`` is
``half_backlash_um`` (micrometres), ``--mesh-stiffness`` is ``mesh_stiffness`` (N/m),
``--v0`` is ``v0`` (m/s). ``v0_m_s`` is accepted too, so that the ``params`` object of a
result can be passed back as ``**params``. Unset inputs take the server's defaults.
"""

from gearrattle._stubs import pb

# name -> (message path inside ModelSpec, field, divisor: given value / divisor = SI value).
# Micrometres are divided by 1e6 as the CLI does: one rounding, so the same bits reach
# the server from either client.
_NUMBER_INPUTS = {
    "pinion_teeth": (("gear_pair",), "pinion_teeth", None),
    "gear_teeth": (("gear_pair",), "gear_teeth", None),
    "module_mm": (("gear_pair",), "module_mm", 1.0),
    "pressure_angle_deg": (("gear_pair",), "pressure_angle_deg", 1.0),
    "pinion_inertia": (("gear_pair",), "pinion_inertia_kg_m2", 1.0),
    "gear_inertia": (("gear_pair",), "gear_inertia_kg_m2", 1.0),
    "half_backlash_m": (("gear_pair",), "half_backlash_m", 1.0),
    "half_backlash_um": (("gear_pair",), "half_backlash_m", 1e6),
    "mesh_stiffness": (("gear_pair",), "mesh_stiffness_n_per_m", 1.0),
    "damping_ratio": (("gear_pair",), "damping_ratio", 1.0),
    "mean_force": (("loading",), "mean_force_n", 1.0),
    "load_ratio": (("loading",), "load_ratio", 1.0),
    "force_amplitude": (("loading",), "force_amplitude_n", 1.0),
    "frequency_hz": (("loading",), "frequency_hz", 1.0),
    "phase_rad": (("loading",), "phase_rad", 1.0),
    "driving_mean_torque": (("loading", "torques"), "driving_mean_nm", 1.0),
    "driving_torque_amplitude": (("loading", "torques"), "driving_amplitude_nm", 1.0),
    "load_mean_torque": (("loading", "torques"), "load_mean_nm", 1.0),
    "load_torque_amplitude": (("loading", "torques"), "load_amplitude_nm", 1.0),
    "x0_m": (("initial_state",), "x_m", 1.0),
    "x0_um": (("initial_state",), "x_m", 1e6),
    "v0": (("initial_state",), "v_m_s", 1.0),
    "v0_m_s": (("initial_state",), "v_m_s", 1.0),
    "rtol": (("solver",), "relative_tolerance", 1.0),
    "atol_m": (("solver",), "absolute_tolerance_m", 1.0),
}
_CHOICE_INPUTS = {
    "damping": (("damping",), {"nonlinear": pb.DAMPING_LAW_NONLINEAR,
                               "linear": pb.DAMPING_LAW_LINEAR}),
    "solver": (("solver", "kind"), {"exact": pb.SOLVER_KIND_EXACT,
                                    "cvode": pb.SOLVER_KIND_CVODE}),
    "cvode_method": (("solver", "cvode_method"), {"adams": pb.CVODE_METHOD_ADAMS,
                                                  "bdf": pb.CVODE_METHOD_BDF}),
}
# Several names for one field (the flag pairs --half-backlash-um/-m, --x0-um/-m, --v0).
_SAME_FIELD = {"half_backlash_um": "half_backlash_m", "x0_um": "x0_m", "v0_m_s": "v0"}

MODEL_INPUTS = tuple(_NUMBER_INPUTS) + tuple(_CHOICE_INPUTS)
STEADY_INPUTS = ("max_periods", "max_multiplicity", "samples_per_period")

# The sweep axis names the CLI accepts besides the server's (proto) names.
_SWEEP_ALIASES = {
    "alpha": "load_ratio",
    "mean_force": "mean_force_n",
    "force_amplitude": "force_amplitude_n",
    "mesh_stiffness": "mesh_stiffness_n_per_m",
    "pinion_inertia": "pinion_inertia_kg_m2",
    "gear_inertia": "gear_inertia_kg_m2",
}


def _message(spec, path):
    for name in path:
        spec = getattr(spec, name)
    return spec


def model_spec(**inputs):
    """A gearrattle.v1.ModelSpec from flag-named keyword arguments (None means unset).

    Unknown names and unknown choice values raise TypeError / ValueError here, before
    anything is sent; everything about ranges is the server's to judge.
    """
    spec = pb.ModelSpec()
    given_fields = {}
    for name, value in inputs.items():
        if value is None:
            continue
        field_key = _SAME_FIELD.get(name, name)
        if field_key in given_fields:
            raise TypeError(f"{name!r} and {given_fields[field_key]!r} set the same input")
        given_fields[field_key] = name
        if name in _NUMBER_INPUTS:
            path, field, divisor = _NUMBER_INPUTS[name]
            message = _message(spec, path)
            if divisor is None:
                if int(value) != value:
                    raise ValueError(f"{name} must be a whole number, got {value!r}")
                setattr(message, field, int(value))
            else:
                setattr(message, field, float(value) / divisor if divisor != 1.0
                        else float(value))
        elif name in _CHOICE_INPUTS:
            path, choices = _CHOICE_INPUTS[name]
            if value not in choices:
                raise ValueError(f"{name} = {value!r} is not one of: {', '.join(choices)}")
            setattr(_message(spec, path[:-1]), path[-1], choices[value])
        else:
            raise TypeError(f"unknown model input {name!r} (the CLI's flag names, dashes as "
                            f"underscores: {', '.join(sorted(MODEL_INPUTS))})")
    return spec


def steady_options(max_periods=None, max_multiplicity=None, samples_per_period=None):
    options = pb.SteadyOptions()
    if max_periods is not None:
        options.max_periods = int(max_periods)
    if max_multiplicity is not None:
        options.max_multiplicity = int(max_multiplicity)
    if samples_per_period is not None:
        options.samples_per_period = int(samples_per_period)
    return options


def split_inputs(inputs):
    """(model inputs, steady-option inputs) of one keyword-argument dict."""
    model = {k: v for k, v in inputs.items() if k not in STEADY_INPUTS}
    options = {k: v for k, v in inputs.items() if k in STEADY_INPUTS}
    return model, options


def canonical_sweep_parameter(name):
    """The server's name of a sweep axis: 'mesh-stiffness' -> 'mesh_stiffness_n_per_m'."""
    name = name.replace("-", "_")
    return _SWEEP_ALIASES.get(name, name)


_SWEEP_TARGETS = {
    "load_ratio": ("loading", "load_ratio", float),
    "mean_force_n": ("loading", "mean_force_n", float),
    "force_amplitude_n": ("loading", "force_amplitude_n", float),
    "frequency_hz": ("loading", "frequency_hz", float),
    "phase_rad": ("loading", "phase_rad", float),
    "mesh_stiffness_n_per_m": ("gear_pair", "mesh_stiffness_n_per_m", float),
    "damping_ratio": ("gear_pair", "damping_ratio", float),
    "half_backlash_m": ("gear_pair", "half_backlash_m", float),
    "module_mm": ("gear_pair", "module_mm", float),
    "pressure_angle_deg": ("gear_pair", "pressure_angle_deg", float),
    "pinion_inertia_kg_m2": ("gear_pair", "pinion_inertia_kg_m2", float),
    "gear_inertia_kg_m2": ("gear_pair", "gear_inertia_kg_m2", float),
    "pinion_teeth": ("gear_pair", "pinion_teeth", lambda v: int(round(v))),
    "gear_teeth": ("gear_pair", "gear_teeth", lambda v: int(round(v))),
}


def with_sweep_value(spec, parameter, value):
    """A copy of spec with one sweep axis set, to report a point's own inputs; the spec
    itself when this client does not know the axis."""
    target = _SWEEP_TARGETS.get(parameter)
    if target is None:
        return spec
    copy = pb.ModelSpec()
    copy.CopyFrom(spec)
    message, field, convert = target
    setattr(getattr(copy, message), field, convert(value))
    return copy


def merged_over_defaults(defaults, spec):
    """spec with every unset field taken from the server's defaults (Describe)."""
    merged = pb.ModelSpec()
    merged.CopyFrom(defaults)
    merged.MergeFrom(spec)  # set fields and oneof cases of spec win
    if spec.loading.WhichOneof("amplitude") == "torques" and not spec.loading.HasField(
            "mean_force_n"):
        merged.loading.ClearField("mean_force_n")
    return merged


def _choice_name(name, value):
    choices = _CHOICE_INPUTS[name][1]
    for text, number in choices.items():
        if number == value:
            return text
    return next(iter(choices))  # UNSPECIFIED (0) means the first choice: the default


def params_from_spec(spec, options=None):
    """The ``params`` object of `gearrattle steady --json` for a (merged) spec."""
    params = {"damping": _choice_name("damping", spec.damping)}
    pair = spec.gear_pair
    for key, field in (("module_mm", "module_mm"), ("pinion_teeth", "pinion_teeth"),
                       ("gear_teeth", "gear_teeth"), ("pinion_inertia", "pinion_inertia_kg_m2"),
                       ("gear_inertia", "gear_inertia_kg_m2"),
                       ("pressure_angle_deg", "pressure_angle_deg"),
                       ("half_backlash_m", "half_backlash_m"),
                       ("mesh_stiffness", "mesh_stiffness_n_per_m"),
                       ("damping_ratio", "damping_ratio")):
        if pair.HasField(field):
            params[key] = getattr(pair, field)
    loading = spec.loading
    amplitude = loading.WhichOneof("amplitude")
    if amplitude == "torques":
        torques = loading.torques
        params.update(driving_mean_torque=torques.driving_mean_nm,
                      driving_torque_amplitude=torques.driving_amplitude_nm,
                      load_mean_torque=torques.load_mean_nm,
                      load_torque_amplitude=torques.load_amplitude_nm)
    else:
        if loading.HasField("mean_force_n"):
            params["mean_force"] = loading.mean_force_n
        if amplitude == "load_ratio":
            params["load_ratio"] = loading.load_ratio
        elif amplitude == "force_amplitude_n":
            params["force_amplitude"] = loading.force_amplitude_n
    if loading.HasField("frequency_hz"):
        params["frequency_hz"] = loading.frequency_hz
    if loading.HasField("phase_rad"):
        params["phase_rad"] = loading.phase_rad
    params["x0_m"] = spec.initial_state.x_m
    params["v0_m_s"] = spec.initial_state.v_m_s
    params["solver"] = _choice_name("solver", spec.solver.kind)
    if spec.solver.kind == pb.SOLVER_KIND_CVODE:
        params["cvode_method"] = _choice_name("cvode_method", spec.solver.cvode_method)
        if spec.solver.HasField("relative_tolerance"):
            params["rtol"] = spec.solver.relative_tolerance
        if spec.solver.HasField("absolute_tolerance_m"):
            params["atol_m"] = spec.solver.absolute_tolerance_m
    if options is not None:
        if options.HasField("max_periods"):
            params["max_periods"] = options.max_periods
        if options.HasField("max_multiplicity"):
            params["max_multiplicity"] = options.max_multiplicity
    return params
