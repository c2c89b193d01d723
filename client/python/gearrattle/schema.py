"""The model inputs as the proto defines them, read through the descriptors.

Every field of ModelSpec (and of the messages inside it) and of the options messages
(SteadyOptions, ShootingOptions, LyapunovOptions) with an (input) option
(proto/gearrattle/v1/options.proto) is an input. Its keyword argument
and JSON key is its canonical flag with '-' as '_' ("pinion_inertia"); its aliases, its
proto field name and its micrometre twin ("half_backlash_um") are accepted too, compared
without regard to case or to '-' against '_'. The CLI reads the same options (its
client/cli/input_schema.cc), so both clients know the same inputs by the same names.
"""

from dataclasses import dataclass, field as dataclass_field
import re

from gearrattle._stubs import options_pb2, pb

MODEL = "model"
STEADY = "options"  # SteadyOptions (the kinds below sit at "options" in their requests too)
SHOOTING = "shooting"
LYAPUNOV = "lyapunov"
# The kinds of input a call of each sort accepts: the model and one options message.
STEADY_CALL = (MODEL, STEADY)
SHOOTING_CALL = (MODEL, SHOOTING)
LYAPUNOV_CALL = (MODEL, LYAPUNOV)


def normalize(name):
    """'Half-Backlash-um' -> 'half_backlash_um'."""
    return name.replace("-", "_").lower()


def _enum_prefix(enum_type):
    """DampingLaw -> 'DAMPING_LAW_'."""
    return re.sub(r"(?<!^)(?=[A-Z])", "_", enum_type.name).upper() + "_"


def choice_name(value):
    """The name an enum value prints as: DAMPING_LAW_NONLINEAR -> 'nonlinear'."""
    prefix = _enum_prefix(value.type)
    name = value.name[len(prefix):] if value.name.startswith(prefix) else value.name
    return name.lower()


def find_choice(enum_type, name):
    """The enum value a user's name selects (UNSPECIFIED is no choice), or None."""
    wanted = normalize(name)
    for value in enum_type.values:
        if value.number == 0:
            continue
        aliases = value.GetOptions().Extensions[options_pb2.choice].aliases
        if choice_name(value) == wanted or wanted in (normalize(a) for a in aliases):
            return value
    return None


@dataclass
class InputField:
    root: str                      # MODEL, STEADY, SHOOTING or LYAPUNOV
    path: list                     # field descriptors from the root message down
    flag: str                      # canonical, dashed: "pinion-inertia"
    key: str                       # "pinion_inertia"
    names: set = dataclass_field(default_factory=set)
    micrometre_flag: str = ""
    unit: str = ""
    help: str = ""
    element_form: str = ""

    @property
    def field(self):
        return self.path[-1]

    @property
    def relative_path(self):
        return ".".join(f.name for f in self.path)

    @property
    def request_path(self):
        return f"{'model' if self.root == MODEL else 'options'}.{self.relative_path}"

    def choices(self):
        if self.field.enum_type is None:
            return []
        return [choice_name(v) for v in self.field.enum_type.values if v.number != 0]


def _collect(root, message, prefix, out):
    for f in message.fields:
        path = prefix + [f]
        if f.GetOptions().HasExtension(options_pb2.input):
            options = f.GetOptions().Extensions[options_pb2.input]
            flag = normalize(options.flag or f.name).replace("_", "-")
            item = InputField(root=root, path=path, flag=flag, key=normalize(flag),
                              micrometre_flag=options.micrometre_flag, unit=options.unit,
                              help=options.help, element_form=options.element_form)
            item.names = {item.key, normalize(f.name), *(normalize(a) for a in options.aliases)}
            if options.micrometre_flag:
                item.names.add(normalize(options.micrometre_flag))
            out.append(item)
        elif f.message_type is not None and f.label != f.LABEL_REPEATED:
            _collect(root, f.message_type, path, out)


def _build():
    fields = []
    _collect(MODEL, pb.ModelSpec.DESCRIPTOR, [], fields)
    _collect(STEADY, pb.SteadyOptions.DESCRIPTOR, [], fields)
    _collect(SHOOTING, pb.ShootingOptions.DESCRIPTOR, [], fields)
    _collect(LYAPUNOV, pb.LyapunovOptions.DESCRIPTOR, [], fields)
    # One namespace per call (the model and one options message); two options messages
    # may share a name (max_multiplicity), as the CLI's commands do.
    by_call = {}
    for call in (STEADY_CALL, SHOOTING_CALL, LYAPUNOV_CALL):
        seen = {}
        for item in (i for i in fields if i.root in call):
            for name in item.names:
                if name in seen:
                    raise RuntimeError(f"input name {name!r} is used by "
                                       f"{seen[name].request_path} and {item.request_path}")
                seen[name] = item
        by_call[call] = seen
    return fields, by_call


FIELDS, _BY_CALL = _build()


def find(name, call=STEADY_CALL):
    """(InputField, micrometres) for a name among the inputs of `call`, or (None, False)."""
    item = _BY_CALL[call].get(normalize(name))
    if item is None:
        return None, False
    return item, bool(item.micrometre_flag) and normalize(item.micrometre_flag) == normalize(name)


def find_by_request_path(path, call=STEADY_CALL):
    return next((item for item in FIELDS if item.request_path == path and item.root in call),
                None)


SWEEP_PREFIX = "SWEEP_PARAMETER_"


def sweep_parameter(name):
    """The SweepParameter number for a name: the value's own ('mesh_stiffness_n_per_m') or
    any name of the input it sets ('mesh-stiffness', 'alpha'); ValueError otherwise."""
    item, _ = find(name)
    known = []
    for value in pb.SweepParameter.DESCRIPTOR.values:
        if value.number == 0:
            continue
        sets = value.GetOptions().Extensions[options_pb2.sets]
        if normalize(name) == choice_name(value) or (
                item is not None and item.root == MODEL and item.relative_path == sets):
            return value.number
        known.append(choice_name(value))
    raise ValueError(f"{name!r} is not a sweep parameter; one of: {', '.join(known)}")


def sweep_parameter_name(number):
    return choice_name(pb.SweepParameter.DESCRIPTOR.values_by_number[number])


def input_of_sweep_parameter(number):
    """The InputField a SweepParameter sets (its (sets) option)."""
    value = pb.SweepParameter.DESCRIPTOR.values_by_number[number]
    return find_by_request_path("model." + value.GetOptions().Extensions[options_pb2.sets])
