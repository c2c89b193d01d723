"""End-to-end: a catalogue of malformed requests against a real gearrattle-server.

Every case is one request that a careless or hostile client could send: non-finite
numbers in every double field, physically impossible values (zero or negative masses,
stiffness, teeth, module, frequency), damping at or above critical, alpha = 0,
contradictory force and torque inputs, bad sample steps and times, runs and sweeps over
the server's limits, unknown enum values, empty and oversized messages, sweeps over
parameters that do not exist. Each must be answered with INVALID_ARGUMENT (or
RESOURCE_EXHAUSTED for a limit) carrying a google.rpc.BadRequest whose violations name
the offending field, and the server must still answer health checks afterwards.

The second half sends the same classes through the gearrattle CLI: exit code 2 (caught
by the CLI) or 3 (rejected by the server), and one line on stderr that names the flag.
"""

import math
import os
import subprocess
import sys

import grpc
import pytest

from gearrattle.v1 import gearrattle_pb2 as pb
from gearrattle.v1 import gearrattle_pb2_grpc as pb_grpc
from gearrattle._rpc.google.rpc import error_details_pb2, status_pb2

NAN, INF = math.nan, math.inf
INVALID = grpc.StatusCode.INVALID_ARGUMENT
LIMIT = grpc.StatusCode.RESOURCE_EXHAUSTED
# An unknown enum value: proto3 keeps it as an integer, a careless server would cast it.
UNKNOWN_ENUM = 77


# ---------------------------------------------------------------------------------
# Requests

def simulate_request():
    """A valid Simulate request (0.1 s, 1 ms samples) that each case then breaks."""
    return pb.SimulateRequest(t_end_s=0.1, sample_dt_s=1e-3)


def steady_request():
    return pb.SteadyStateRequest()  # every field at its default: valid


def sweep_request():
    request = pb.SweepRequest()
    request.inner.parameter = pb.SWEEP_PARAMETER_LOAD_RATIO
    request.inner.values.extend([0.5, 0.6])
    return request


BASE = {"Simulate": simulate_request, "SteadyState": steady_request, "Sweep": sweep_request}


def set_path(message, path, value):
    """Sets a dotted field path; "a.b[i]" sets element i of the repeated field b of a,
    appending when b has no element i yet."""
    *parents, last = path.split(".")
    for name in parents:
        message = getattr(message, name)
    if last.endswith("]"):
        name, index = last[:-1].split("[")
        repeated, index = getattr(message, name), int(index)
        if index < len(repeated):
            repeated[index] = value
        else:
            repeated.append(value)
    else:
        setattr(message, last, value)


class Case:
    def __init__(self, name, method, field, code=INVALID, edits=None, build=None):
        self.name = name
        self.method = method
        self.field = field  # the field a violation must name
        self.code = code
        self.edits = edits or {}
        self.build = build

    def request(self):
        message = BASE[self.method]()
        if self.build is not None:
            self.build(message)
        for path, value in self.edits.items():
            set_path(message, path, value)
        return message


# Every double field of the API, with the RPC that carries it. Model fields go through
# SteadyState and Simulate alternately; CVODE tolerances are checked with the CVODE
# solver selected (they are ignored by the exact solver).
MODEL_DOUBLES = [
    "model.gear_pair.module_mm", "model.gear_pair.pressure_angle_deg",
    "model.gear_pair.pinion_inertia_kg_m2", "model.gear_pair.gear_inertia_kg_m2",
    "model.gear_pair.half_backlash_m", "model.gear_pair.mesh_stiffness_n_per_m",
    "model.gear_pair.damping_ratio", "model.loading.forces.mean_force_n",
    "model.loading.forces.load_ratio", "model.loading.forces.force_amplitude_n",
    "model.loading.frequency_hz", "model.loading.phase_rad",
    "model.loading.torques.driving_mean_nm", "model.loading.torques.driving_amplitude_nm",
    "model.loading.torques.load_mean_nm", "model.loading.torques.load_amplitude_nm",
    "model.initial_state.x_m", "model.initial_state.v_m_s",
    "model.solver.relative_tolerance", "model.solver.absolute_tolerance_m",
]
REQUEST_DOUBLES = [
    ("Simulate", "t_end_s"), ("Simulate", "sample_dt_s"), ("Simulate", "sample_times_s[0]"),
    ("SteadyState", "options.x_tolerance_m"),
    ("Sweep", "inner.values[0]"), ("Sweep", "outer.values[0]"),
    ("Sweep", "inner.range.start"), ("Sweep", "inner.range.stop"),
]


def with_cvode(message):
    message.model.solver.kind = pb.SOLVER_KIND_CVODE


def with_outer_frequency(message):
    message.outer.parameter = pb.SWEEP_PARAMETER_FREQUENCY_HZ


def with_inner_range(message):
    message.inner.ClearField("values")
    message.inner.range.steps = 3


def non_finite_cases():
    cases = []
    for index, (label, value) in enumerate([("nan", NAN), ("+inf", INF), ("-inf", -INF)]):
        for field in MODEL_DOUBLES:
            method = "SteadyState" if index != 1 else "Simulate"
            build = with_cvode if field.startswith("model.solver.") else None
            cases.append(Case(f"{field}={label}", method, field, edits={field: value},
                              build=build))
        for method, field in REQUEST_DOUBLES:
            build = (with_outer_frequency if field.startswith("outer.") else
                     with_inner_range if field.startswith("inner.range.") else None)
            cases.append(Case(f"{method}.{field}={label}", method, field,
                              edits={field: value}, build=build))
    return cases


def torques(message, driving_mean=10.0, driving_amplitude=5.0, load_mean=10.0,
            load_amplitude=5.0):
    t = message.model.loading.torques
    t.driving_mean_nm, t.driving_amplitude_nm = driving_mean, driving_amplitude
    t.load_mean_nm, t.load_amplitude_nm = load_mean, load_amplitude


def sweep_torque_with_forces(message):
    message.inner.parameter = pb.SWEEP_PARAMETER_DRIVING_MEAN_NM  # the default forces load


def zero_torque_amplitudes(message):
    torques(message, driving_amplitude=0.0, load_amplitude=0.0)


def sweep_force_with_torques(message):
    torques(message)  # the sweep's inner axis is load_ratio: a force


def oversized_sweep(message):
    message.inner.values[:] = [0.5 + 1e-4 * i for i in range(400)]
    message.outer.parameter = pb.SWEEP_PARAMETER_FREQUENCY_HZ
    message.outer.values.extend([10.0 + i for i in range(251)])  # 400 * 251 > 10^5 points


def oversized_range(message):
    # 10^9 points asked for in a few bytes: refused before anything is built.
    message.inner.ClearField("values")
    message.inner.range.start, message.inner.range.stop = 0.5, 1.0
    message.inner.range.steps = 1_000_000_000


def mixed_amplitude_axes(message):
    # Both forms of F_p: the outer value would override the inner one (both are named).
    message.outer.parameter = pb.SWEEP_PARAMETER_FORCE_AMPLITUDE_N
    message.outer.values.extend([1000.0, 2000.0])


def many_sample_times(message):
    # 2 * 10^5 sorted times in range: a large but well-formed message (1.6 MB).
    message.t_end_s = 1.0
    message.sample_times_s.extend([i * 1e-6 for i in range(200_000)])
    message.sample_times_s[1000] = -1.0


def unsorted_sample_times(message):
    message.sample_times_s.extend([0.05, 0.01])


def same_axis_twice(message):
    message.outer.parameter = pb.SWEEP_PARAMETER_LOAD_RATIO
    message.outer.values.append(0.7)


def outer_values_without_parameter(message):
    message.outer.values.append(20.0)


def unknown_channel(message):
    message.channels.extend([pb.CHANNEL_X, UNKNOWN_ENUM])


def empty_simulate(message):
    message.Clear()


def empty_sweep(message):
    message.Clear()


def fractional_teeth(message):
    message.inner.parameter = pb.SWEEP_PARAMETER_PINION_TEETH
    message.inner.values[:] = [25.5]


PHYSICAL_CASES = [
    Case("pinion inertia 0", "SteadyState", "model.gear_pair.pinion_inertia_kg_m2",
         edits={"model.gear_pair.pinion_inertia_kg_m2": 0.0}),
    Case("gear inertia negative", "Simulate", "model.gear_pair.gear_inertia_kg_m2",
         edits={"model.gear_pair.gear_inertia_kg_m2": -1.63e-4}),
    Case("stiffness 0", "SteadyState", "model.gear_pair.mesh_stiffness_n_per_m",
         edits={"model.gear_pair.mesh_stiffness_n_per_m": 0.0}),
    Case("stiffness negative", "Simulate", "model.gear_pair.mesh_stiffness_n_per_m",
         edits={"model.gear_pair.mesh_stiffness_n_per_m": -1e8}),
    Case("half backlash 0", "SteadyState", "model.gear_pair.half_backlash_m",
         edits={"model.gear_pair.half_backlash_m": 0.0}),
    Case("pinion teeth 0", "SteadyState", "model.gear_pair.pinion_teeth",
         edits={"model.gear_pair.pinion_teeth": 0}),
    Case("gear teeth negative", "Simulate", "model.gear_pair.gear_teeth",
         edits={"model.gear_pair.gear_teeth": -46}),
    Case("pinion teeth absurd", "SteadyState", "model.gear_pair.pinion_teeth",
         edits={"model.gear_pair.pinion_teeth": 2_000_000_000}),
    Case("module 0", "SteadyState", "model.gear_pair.module_mm",
         edits={"model.gear_pair.module_mm": 0.0}),
    Case("module negative", "Simulate", "model.gear_pair.module_mm",
         edits={"model.gear_pair.module_mm": -2.0}),
    Case("pressure angle 90", "SteadyState", "model.gear_pair.pressure_angle_deg",
         edits={"model.gear_pair.pressure_angle_deg": 90.0}),
    Case("frequency 0", "SteadyState", "model.loading.frequency_hz",
         edits={"model.loading.frequency_hz": 0.0}),
    Case("frequency negative", "Simulate", "model.loading.frequency_hz",
         edits={"model.loading.frequency_hz": -20.0}),
    Case("damping ratio 1 (critical)", "SteadyState", "model.gear_pair.damping_ratio",
         edits={"model.gear_pair.damping_ratio": 1.0}),
    Case("damping ratio 1.5", "Simulate", "model.gear_pair.damping_ratio",
         edits={"model.gear_pair.damping_ratio": 1.5}),
    Case("damping ratio negative", "SteadyState", "model.gear_pair.damping_ratio",
         edits={"model.gear_pair.damping_ratio": -0.05}),
    Case("alpha 0", "SteadyState", "model.loading.forces.load_ratio",
         edits={"model.loading.forces.load_ratio": 0.0}),
    Case("alpha of the other sign than F_m", "Simulate", "model.loading.forces.load_ratio",
         edits={"model.loading.forces.mean_force_n": -600.0, "model.loading.forces.load_ratio": 0.5}),
    Case("F_m 0 with alpha", "SteadyState", "model.loading.forces.mean_force_n",
         edits={"model.loading.forces.mean_force_n": 0.0, "model.loading.forces.load_ratio": 0.5}),
    Case("force amplitude 0", "SteadyState", "model.loading.forces.force_amplitude_n",
         edits={"model.loading.forces.force_amplitude_n": 0.0}),
    Case("force amplitude negative", "Simulate", "model.loading.forces.force_amplitude_n",
         edits={"model.loading.forces.force_amplitude_n": -300.0}),
    Case("sweep over a torque while forces load", "Sweep", "inner.parameter",
         build=sweep_torque_with_forces),
    Case("torques with no resulting amplitude", "Simulate", "model.loading.torques",
         build=zero_torque_amplitudes),
    Case("sweep over a force while torques load", "Sweep", "inner.parameter",
         build=sweep_force_with_torques),
    Case("frequency above 1000 w_n", "SteadyState", "model.loading.frequency_hz",
         edits={"model.loading.frequency_hz": 1e9}),
    Case("CVODE relative tolerance 0", "SteadyState", "model.solver.relative_tolerance",
         build=with_cvode, edits={"model.solver.relative_tolerance": 0.0}),
]

REQUEST_CASES = [
    Case("sample step negative", "Simulate", "sample_dt_s", edits={"sample_dt_s": -1e-3}),
    Case("t_end 0", "Simulate", "t_end_s", edits={"t_end_s": 0.0}),
    Case("t_end negative", "Simulate", "t_end_s", edits={"t_end_s": -1.0}),
    Case("t_end huge", "Simulate", "t_end_s", code=LIMIT, edits={"t_end_s": 1e9}),
    Case("t_end beyond 2^53 periods", "Simulate", "t_end_s", edits={"t_end_s": 1e300},
         code=None),  # core or the limit may answer first: either code, same field
    Case("periods over the limit at high frequency", "Simulate", "t_end_s", code=LIMIT,
         edits={"t_end_s": 5000.0, "model.loading.frequency_hz": 1000.0}),
    Case("samples over the limit", "Simulate", "sample_dt_s", code=LIMIT,
         edits={"t_end_s": 100.0, "sample_dt_s": 1e-7}),
    Case("chunk over the limit", "Simulate", "chunk_samples", code=LIMIT,
         edits={"chunk_samples": 10_000_000}),
    Case("sample times unsorted", "Simulate", "sample_times_s[1]", build=unsorted_sample_times),
    Case("sample time after t_end", "Simulate", "sample_times_s[0]",
         edits={"sample_times_s[0]": 5.0}),
    Case("many sample times, one negative", "Simulate", "sample_times_s[1000]",
         build=many_sample_times),
    Case("max periods 0", "SteadyState", "options.max_periods", edits={"options.max_periods": 0}),
    Case("max periods over the limit", "SteadyState", "options.max_periods", code=LIMIT,
         edits={"options.max_periods": 5_000_000}),
    Case("max multiplicity 0", "SteadyState", "options.max_multiplicity",
         edits={"options.max_multiplicity": 0}),
    Case("samples per period negative", "SteadyState", "options.samples_per_period",
         edits={"options.samples_per_period": -5}),
    Case("samples per period over the limit", "SteadyState", "options.samples_per_period",
         code=LIMIT, edits={"options.samples_per_period": 100_000}),
    Case("orbit over the limit", "SteadyState", "options.samples_per_period", code=LIMIT,
         edits={"options.max_multiplicity": 64, "options.samples_per_period": 8192}),
    Case("x tolerance too loose", "SteadyState", "options.x_tolerance_m",
         edits={"options.x_tolerance_m": 1.0}),
    Case("sweep max periods 1", "Sweep", "options.max_periods",
         edits={"options.max_periods": 1}),
    Case("sweep x tolerance nan", "Sweep", "options.x_tolerance_m",
         edits={"options.x_tolerance_m": NAN}),
    Case("sweep initial velocity inf", "Sweep", "model.initial_state.v_m_s",
         edits={"model.initial_state.v_m_s": INF}),
    Case("sweep CVODE relative tolerance nan", "Sweep", "model.solver.relative_tolerance",
         build=with_cvode, edits={"model.solver.relative_tolerance": NAN}),
    Case("sweep base damping ratio nan (not swept)", "Sweep", "model.gear_pair.damping_ratio",
         edits={"model.gear_pair.damping_ratio": NAN}),
    Case("sweep samples per period over the limit", "Sweep", "options.samples_per_period",
         code=LIMIT, edits={"options.samples_per_period": 100_000}),
    Case("unknown damping law", "SteadyState", "model.damping",
         edits={"model.damping": UNKNOWN_ENUM}),
    Case("unknown solver", "Simulate", "model.solver.kind",
         edits={"model.solver.kind": UNKNOWN_ENUM}),
    Case("unknown CVODE method", "SteadyState", "model.solver.cvode_method",
         edits={"model.solver.cvode_method": UNKNOWN_ENUM}),
    Case("unknown channel", "Simulate", "channels[1]", build=unknown_channel),
    Case("unknown continuation", "Sweep", "continuation", edits={"continuation": UNKNOWN_ENUM}),
    Case("unknown sweep parameter", "Sweep", "inner.parameter",
         edits={"inner.parameter": UNKNOWN_ENUM}),
    Case("unknown outer sweep parameter", "Sweep", "outer.parameter",
         build=outer_values_without_parameter),
    Case("sweep axis without values", "Sweep", "inner.values",
         edits={"inner.parameter": pb.SWEEP_PARAMETER_FREQUENCY_HZ},
         build=lambda m: m.inner.ClearField("values")),
    Case("sweep over one parameter twice", "Sweep", "outer.parameter", build=same_axis_twice),
    Case("sweep over fractional teeth", "Sweep", "inner.values[0]", build=fractional_teeth),
    Case("sweep over the point limit", "Sweep", "inner.values", code=LIMIT,
         build=oversized_sweep),
    Case("sweep range over the point limit", "Sweep", "inner.range.steps", code=LIMIT,
         build=oversized_range),
    Case("sweep over both forms of the amplitude", "Sweep", "outer.parameter",
         build=mixed_amplitude_axes),
    Case("empty Simulate request", "Simulate", "t_end_s", build=empty_simulate),
    Case("empty Sweep request", "Sweep", "inner.parameter", build=empty_sweep),
]

CATALOGUE = non_finite_cases() + PHYSICAL_CASES + REQUEST_CASES


def test_the_catalogue_has_at_least_50_distinct_requests():
    serialized = {(case.method, case.request().SerializeToString()) for case in CATALOGUE}
    assert len(serialized) == len(CATALOGUE), "two cases send the same bytes"
    assert len(CATALOGUE) >= 50


# ---------------------------------------------------------------------------------
# Talking to the server

@pytest.fixture(scope="module")
def channel(server):
    with grpc.insecure_channel(server.address) as channel:
        yield channel


@pytest.fixture(scope="module")
def stub(channel):
    return pb_grpc.GearRattleStub(channel)


def call(stub, method, request, timeout_s=30):
    """The RpcError the call ends with, or None if it succeeded."""
    try:
        if method == "SteadyState":
            stub.SteadyState(request, timeout=timeout_s)
        else:
            for _ in getattr(stub, method)(request, timeout=timeout_s):
                pass
    except grpc.RpcError as error:
        return error
    return None


def field_violations(error):
    for key, value in error.trailing_metadata() or ():
        if key == "grpc-status-details-bin":
            rich = status_pb2.Status.FromString(value)
            found = []
            for detail in rich.details:
                bad_request = error_details_pb2.BadRequest()
                if detail.Unpack(bad_request):
                    found += [(v.field, v.description) for v in bad_request.field_violations]
            return found
    return []


def health_status(channel):
    """grpc.health.v1 Check for the whole server; SERVING is the enum value 1."""
    check = channel.unary_unary("/grpc.health.v1.Health/Check",
                                request_serializer=lambda raw: raw,
                                response_deserializer=lambda raw: raw)
    return check(b"", timeout=10)


@pytest.mark.parametrize("case", CATALOGUE, ids=[case.name for case in CATALOGUE])
def test_malformed_request_is_rejected_naming_the_field(stub, case):
    error = call(stub, case.method, case.request())
    assert error is not None, "the server accepted a malformed request"
    allowed = (INVALID, LIMIT) if case.code is None else (case.code,)
    assert error.code() in allowed, (error.code(), error.details())
    violations = field_violations(error)
    fields = [field for field, _ in violations]
    assert case.field in fields, (fields, error.details())
    for field, description in violations:
        assert description, f"{field}: a violation must say what is allowed"


def test_oversized_message_is_refused_and_the_server_carries_on(stub, channel):
    # 5 MiB of sample times: over gRPC's default 4 MiB receive limit, refused by the
    # transport before any of our code sees it (so no field can be named).
    request = simulate_request()
    request.sample_times_s.extend([0.0] * (5 * 1024 * 1024 // 8))
    error = call(stub, "Simulate", request)
    assert error is not None and error.code() == LIMIT, error
    assert health_status(channel) == b"\x08\x01"


def test_garbage_bytes_are_refused_and_the_server_carries_on(channel):
    raw = channel.unary_unary("/gearrattle.v1.GearRattle/SteadyState",
                              request_serializer=lambda raw: raw,
                              response_deserializer=lambda raw: raw)
    for garbage in (b"\xff" * 64, b"\x0a\xff\xff\xff\xff\x0f", b"\x12\x05abc"):
        with pytest.raises(grpc.RpcError) as caught:
            raw(garbage, timeout=10)
        assert caught.value.code() != grpc.StatusCode.OK
    assert health_status(channel) == b"\x08\x01"


def test_server_answers_health_checks_after_the_whole_catalogue(stub, channel, server):
    for case in CATALOGUE:
        call(stub, case.method, case.request())
    assert health_status(channel) == b"\x08\x01"
    # And it still computes: the default steady state converges.
    response = stub.SteadyState(steady_request(), timeout=60)
    assert response.result.outcome == pb.STEADY_OUTCOME_CONVERGED


# ---------------------------------------------------------------------------------
# The same classes through the CLI

# (command line, exit code, the flag the one-line message must name). Exit 2: the CLI
# refuses the value itself; 3: the server does and the CLI names the flag it came from.
CLI_CASES = [
    (["steady", "--module-mm", "nan"], 2, "--module-mm"),
    (["steady", "--mesh-stiffness", "inf"], 2, "--mesh-stiffness"),
    (["steady", "--pinion-inertia", "-inf"], 2, "--pinion-inertia"),
    (["steady", "--load-ratio", "NaN"], 2, "--load-ratio"),
    (["steady", "--frequency-hz", "1e999"], 2, "--frequency-hz"),
    (["steady", "--pinion-inertia", "0"], 3, "--pinion-inertia"),
    (["steady", "--gear-inertia", "-1e-4"], 3, "--gear-inertia"),
    (["steady", "--mesh-stiffness", "-1e8"], 3, "--mesh-stiffness"),
    (["steady", "--pinion-teeth", "0"], 3, "--pinion-teeth"),
    (["steady", "--gear-teeth", "2.5"], 2, "--gear-teeth"),
    (["steady", "--module-mm", "0"], 3, "--module-mm"),
    # Ranges are judged by the server alone (one rule, in core): exit 3, the flag named.
    (["steady", "--frequency-hz", "0"], 3, "--frequency-hz"),
    (["steady", "--damping-ratio", "1"], 3, "--damping-ratio"),
    (["steady", "--load-ratio", "0"], 3, "--load-ratio"),
    (["steady", "--half-backlash-um", "0"], 3, "--half-backlash-um"),
    (["steady", "--mean-force", "600", "--driving-mean-torque", "10"], 2, "--mean-force"),
    (["steady", "--load-ratio", "0.5", "--force-amplitude", "300"], 2, "--force-amplitude"),
    (["steady", "--damping", "viscous"], 2, "--damping"),
    (["steady", "--solver", "euler"], 2, "--solver"),
    (["steady", "--max-periods", "0"], 3, "--max-periods"),
    (["steady", "--max-periods", "99999999"], 3, "--max-periods"),
    (["simulate", "--t-end", "0.1", "--sample-dt", "0"], 2, "--sample-dt"),
    (["simulate", "--t-end", "0.1", "--sample-dt", "-1e-3"], 2, "--sample-dt"),
    (["simulate", "--t-end", "nan", "--sample-dt", "1e-3"], 2, "--t-end"),
    (["simulate", "--t-end", "1e9", "--sample-dt", "1"], 3, "--t-end"),
    (["simulate", "--t-end", "100", "--sample-dt", "1e-7"], 3, "--sample-dt"),
    # The parameter names come from the proto, so the CLI knows them itself.
    (["sweep", "--param", "gravity", "--values", "1,2"], 2, "--param"),
    (["sweep", "--param", "load_ratio", "--values", "0.5", "--outer-param",
      "force_amplitude", "--outer-values", "1000"], 3, "--outer-param"),
    (["sweep", "--param", "load_ratio", "--values", "0.5,nan"], 2, "--values"),
    (["sweep", "--param", "load_ratio", "--from", "0.1", "--to", "1", "--steps", "200000"],
     3, "--steps"),
]


@pytest.mark.parametrize("arguments,code,flag", CLI_CASES,
                         ids=[" ".join(arguments) for arguments, _, _ in CLI_CASES])
def test_cli_rejects_bad_input_in_one_line_naming_the_flag(cli, server, arguments, code, flag):
    result = cli(*arguments, server=server.address, timeout_s=60)
    assert result.returncode == code, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    message = [line for line in lines if line.startswith("error:")]
    assert len(message) == 1, result.stderr
    assert flag in message[0], result.stderr
    # Nothing but the error line and the pointer to --help.
    assert all(line == message[0] or line.startswith("(see `gearrattle") for line in lines), \
        result.stderr
