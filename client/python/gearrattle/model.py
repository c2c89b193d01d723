"""Model inputs as keyword arguments named like the CLI's flags.

The names come from the proto (gearrattle.schema): a flag's Python name is the flag
without its dashes, dashes turned into underscores, in the flag's unit: ``--load-ratio``
is ``load_ratio``, ``--half-backlash-um`` is ``half_backlash_um`` (micrometres),
``--mesh-stiffness`` is ``mesh_stiffness`` (N/m). Aliases and the proto field names are
accepted too (``alpha``, ``mesh_stiffness_n_per_m``), so that the ``params`` object of a
result can be passed back as ``**params``. Unset inputs take the server's defaults.
"""

from google.protobuf.descriptor import FieldDescriptor

from gearrattle import schema
from gearrattle._stubs import pb


def _holder(root, item, create):
    """The message that holds item's field inside root (None when not set and not create)."""
    message = root
    for f in item.path[:-1]:
        if not create and not message.HasField(f.name):
            return None
        message = getattr(message, f.name)
    return message


def _set(root, item, value, micrometres, given_as):
    f = item.field
    holder = _holder(root, item, create=True)
    if f.label == FieldDescriptor.LABEL_REPEATED:
        element_type = f.message_type
        for element in value:
            if isinstance(element, str):  # the flag's text, "2:300:0.5"
                element = [float(part) for part in element.split(":")]
            parts = ([element[p.name] for p in element_type.fields] if isinstance(element, dict)
                     else list(element))
            if len(parts) != len(element_type.fields):
                raise ValueError(f"{given_as}: each element needs {item.element_form}")
            new = getattr(holder, f.name).add()
            for part, number in zip(element_type.fields, parts):
                setattr(new, part.name, int(number) if part.type != part.TYPE_DOUBLE
                        else float(number))
        return
    if f.type == FieldDescriptor.TYPE_ENUM:
        choice = schema.find_choice(f.enum_type, str(value))
        if choice is None:
            raise ValueError(f"{given_as} = {value!r} is not one of: {', '.join(item.choices())}")
        setattr(holder, f.name, choice.number)
    elif f.type == FieldDescriptor.TYPE_INT32:
        if int(value) != value:
            raise ValueError(f"{given_as} must be a whole number, got {value!r}")
        setattr(holder, f.name, int(value))
    else:
        # Micrometres are divided by 1e6 as the CLI does: one rounding, the same bits.
        setattr(holder, f.name, float(value) / 1e6 if micrometres else float(value))


def _oneof_conflicts(given):
    """TypeError when two inputs are alternatives of one oneof (the CLI's rule)."""
    chosen = {}
    for name, item in given:
        where = item.root
        for f in item.path:
            if f.containing_oneof is not None:
                key = (where, f.containing_oneof.name)
                other_name, other = chosen.setdefault(key, (name, f))
                if other is not f:
                    raise TypeError(f"conflicting inputs: {name!r} and {other_name!r} are "
                                    f"alternatives ({where}.{f.containing_oneof.name}); give one")
            where += "." + f.name


def _build(inputs, root_kind, message, call=schema.STEADY_CALL):
    given, seen = [], {}
    for name, value in inputs.items():
        if value is None:
            continue
        item, micrometres = schema.find(name, call)
        if item is None:
            known = sorted(i.key for i in schema.FIELDS if i.root in call)
            raise TypeError(f"unknown model input {name!r} (the CLI's flag names, dashes as "
                            f"underscores: {', '.join(known)})")
        if item.root != root_kind:
            continue
        if item.request_path in seen:
            raise TypeError(f"{name!r} and {seen[item.request_path]!r} set the same input")
        seen[item.request_path] = name
        given.append((name, item))
        _set(message, item, value, micrometres, name)
    _oneof_conflicts(given)
    return message


def model_spec_for(call, **inputs):
    """The ModelSpec of a call that accepts the inputs of `call` (schema.SHOOTING_CALL,
    schema.LYAPUNOV_CALL): its options' names are known, and left for the options."""
    return _build(inputs, schema.MODEL, pb.ModelSpec(), call)


def shooting_options(**inputs):
    """A gearrattle.v1.ShootingOptions from the shooting keyword arguments among inputs."""
    return _build(inputs, schema.SHOOTING, pb.ShootingOptions(), schema.SHOOTING_CALL)


def lyapunov_options(**inputs):
    """A gearrattle.v1.LyapunovOptions from the Lyapunov keyword arguments among inputs."""
    return _build(inputs, schema.LYAPUNOV, pb.LyapunovOptions(), schema.LYAPUNOV_CALL)


def model_spec(**inputs):
    """A gearrattle.v1.ModelSpec from flag-named keyword arguments (None means unset).

    Unknown names and unknown choice values raise TypeError / ValueError here, before
    anything is sent; everything about ranges is the server's to judge. Steady-state
    options among the arguments are ignored here (see steady_options).
    """
    return _build(inputs, schema.MODEL, pb.ModelSpec())


def steady_options(**inputs):
    """A gearrattle.v1.SteadyOptions from the steady-state keyword arguments among inputs."""
    return _build(inputs, schema.STEADY, pb.SteadyOptions())


def split_inputs(inputs):
    """(model inputs, steady-option inputs) of one keyword-argument dict."""
    def root_of(name):
        item, _ = schema.find(name)
        return item.root if item is not None else schema.MODEL
    model = {k: v for k, v in inputs.items() if root_of(k) == schema.MODEL}
    options = {k: v for k, v in inputs.items() if root_of(k) == schema.STEADY}
    return model, options


def with_sweep_value(spec, parameter, value):
    """A copy of spec with one sweep parameter (a SweepParameter number) set, to report a
    point's own inputs."""
    item = schema.input_of_sweep_parameter(parameter)
    copy = pb.ModelSpec()
    copy.CopyFrom(spec)
    number = int(round(value)) if item.field.type == FieldDescriptor.TYPE_INT32 else value
    setattr(_holder(copy, item, create=True), item.field.name, number)
    return copy


def merged_over_defaults(defaults, spec, loose_gear_defaults=None):
    """spec with every unset field taken from the server's defaults (Describe), by
    protobuf's merge: a oneof member set in spec replaces the default's; a loose gear
    is filled from loose_gear_defaults (Describe's), as the default model has forces."""
    merged = pb.ModelSpec()
    merged.CopyFrom(defaults)
    merged.MergeFrom(spec)
    if loose_gear_defaults is not None and spec.loading.HasField("loose_gear"):
        loose = pb.LooseGear()
        loose.CopyFrom(loose_gear_defaults)
        loose.MergeFrom(spec.loading.loose_gear)
        merged.loading.loose_gear.CopyFrom(loose)
    return merged


def _value(root, item):
    holder = _holder(root, item, create=False)
    if holder is None:
        return None
    f = item.field
    if f.label == FieldDescriptor.LABEL_REPEATED:
        elements = getattr(holder, f.name)
        return [{p.name: getattr(e, p.name) for p in f.message_type.fields}
                for e in elements] or None
    if f.has_presence and not holder.HasField(f.name):
        return None
    value = getattr(holder, f.name)
    if f.type == FieldDescriptor.TYPE_ENUM:
        return None if value == 0 else schema.choice_name(f.enum_type.values_by_number[value])
    return value


def params_from_spec(spec, options=None):
    """The ``params`` object of `gearrattle steady --json` for a (merged) spec: every input
    set, under its canonical key (the CLI's params_json.cc writes the same)."""
    params = {}
    for item in (i for i in schema.FIELDS if i.root in schema.STEADY_CALL):
        root = spec if item.root == schema.MODEL else options
        if root is None:
            continue
        value = _value(root, item)
        if value is not None:
            params[item.key] = value
    return params
