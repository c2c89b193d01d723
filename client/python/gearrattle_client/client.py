"""GearRattle client: SteadyState as a dict, Simulate as numpy arrays.

Model inputs are keyword arguments with the names of the CLI's "params" objects (SI
units unless the name says otherwise): damping="linear", load_ratio=0.5, mean_force=600,
frequency_hz=20, half_backlash_m=50e-6, x0_m=..., v0_m_s=..., solver="cvode", ...
Unset inputs take the server's defaults, as with the CLI.
"""

import os

import grpc
import numpy as np

from gearrattle.v1 import gearrattle_pb2 as pb
from gearrattle.v1 import gearrattle_pb2_grpc as pb_grpc
from google.rpc import error_details_pb2, status_pb2

DEFAULT_ADDRESS = "127.0.0.1:50051"

# params name -> (proto message path, field); the same names as the CLI's params objects.
_GEAR_PAIR_FIELDS = {
    "pinion_teeth": "pinion_teeth",
    "gear_teeth": "gear_teeth",
    "module_mm": "module_mm",
    "pressure_angle_deg": "pressure_angle_deg",
    "pinion_inertia": "pinion_inertia_kg_m2",
    "gear_inertia": "gear_inertia_kg_m2",
    "half_backlash_m": "half_backlash_m",
    "mesh_stiffness": "mesh_stiffness_n_per_m",
    "damping_ratio": "damping_ratio",
}
_LOADING_FIELDS = {
    "mean_force": "mean_force_n",
    "load_ratio": "load_ratio",
    "force_amplitude": "force_amplitude_n",
    "frequency_hz": "frequency_hz",
    "phase_rad": "phase_rad",
}
_TORQUE_FIELDS = {
    "driving_mean_torque": "driving_mean_nm",
    "driving_torque_amplitude": "driving_amplitude_nm",
    "load_mean_torque": "load_mean_nm",
    "load_torque_amplitude": "load_amplitude_nm",
}
_DAMPING = {"nonlinear": pb.DAMPING_LAW_NONLINEAR, "linear": pb.DAMPING_LAW_LINEAR}
_SOLVER = {"exact": pb.SOLVER_KIND_EXACT, "cvode": pb.SOLVER_KIND_CVODE}
_CVODE_METHOD = {"adams": pb.CVODE_METHOD_ADAMS, "bdf": pb.CVODE_METHOD_BDF}
_SAMPLE_COLUMNS = ("t_s", "x_m", "v_m_s", "a_m_s2", "damping_force_n", "stiffness_force_n",
                   "region")


class GearRattleError(Exception):
    """A failed call: the gRPC code, the server's message and BadRequest violations."""

    def __init__(self, code, message, violations):
        self.code = code
        self.message = message
        self.violations = violations  # [(field, description), ...]
        lines = [f"{code.name}: {message}"]
        lines += [f"  {field}: {description}" for field, description in violations]
        super().__init__("\n".join(lines))


def _error_from(rpc_error):
    violations = []
    for key, value in rpc_error.trailing_metadata() or ():
        if key != "grpc-status-details-bin":
            continue
        rich = status_pb2.Status.FromString(value)
        for detail in rich.details:
            bad_request = error_details_pb2.BadRequest()
            if detail.Unpack(bad_request):
                violations += [(v.field, v.description) for v in bad_request.field_violations]
    return GearRattleError(rpc_error.code(), rpc_error.details(), violations)


def _enum_name(enum_type, value, prefix):
    return enum_type.Name(value)[len(prefix):].lower()


def model_spec(**params):
    """A ModelSpec from params-style keyword arguments; unknown names raise TypeError."""
    spec = pb.ModelSpec()
    for name, value in params.items():
        if value is None:
            continue
        if name in _GEAR_PAIR_FIELDS:
            setattr(spec.gear_pair, _GEAR_PAIR_FIELDS[name], value)
        elif name in _LOADING_FIELDS:
            setattr(spec.loading, _LOADING_FIELDS[name], value)
        elif name in _TORQUE_FIELDS:
            setattr(spec.loading.torques, _TORQUE_FIELDS[name], value)
        elif name == "damping":
            spec.damping = _DAMPING[value]
        elif name == "x0_m":
            spec.initial_state.x_m = value
        elif name == "v0_m_s":
            spec.initial_state.v_m_s = value
        elif name == "solver":
            spec.solver.kind = _SOLVER[value]
        elif name == "cvode_method":
            spec.solver.cvode_method = _CVODE_METHOD[value]
        elif name == "rtol":
            spec.solver.relative_tolerance = value
        elif name == "atol_m":
            spec.solver.absolute_tolerance_m = value
        else:
            raise TypeError(f"unknown model parameter {name!r}")
    return spec


def _columns(samples):
    arrays = {name: np.asarray(getattr(samples, name), dtype=float) for name in _SAMPLE_COLUMNS}
    arrays["region"] = arrays["region"].astype(np.int8)
    return arrays


def _metrics_dict(outcome, periods, multiplicity, points, metrics):
    strobe = points[-1] if len(points) else None
    return {
        "status": _enum_name(pb.ImpactStatus, metrics.status, "IMPACT_STATUS_"),
        "converged": outcome == pb.STEADY_OUTCOME_CONVERGED,
        "outcome": _enum_name(pb.SteadyOutcome, outcome, "STEADY_OUTCOME_"),
        "periods_to_converge": periods,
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
        "orbit_duration_s": metrics.duration_s,
        "strobe_x_m": strobe.x_m if strobe else None,
        "strobe_v_m_s": strobe.v_m_s if strobe else None,
    }


class Client:
    """One channel to a server; address defaults to $GEARRATTLE_SERVER or 127.0.0.1:50051."""

    def __init__(self, address=None, timeout_s=60.0):
        self.address = address or os.environ.get("GEARRATTLE_SERVER", DEFAULT_ADDRESS)
        self.timeout_s = timeout_s  # for unary calls; streams run without a deadline
        self._channel = grpc.insecure_channel(self.address)
        self._stub = pb_grpc.GearRattleStub(self._channel)

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    def steady_state(self, include_orbit=False, max_periods=None, samples_per_period=None,
                     **params):
        """The steady orbit as a dict with the keys of `gearrattle steady --json`; with
        include_orbit, "orbit" holds one steady orbit's samples as numpy arrays."""
        request = pb.SteadyStateRequest(model=model_spec(**params), include_orbit=include_orbit)
        if max_periods is not None:
            request.options.max_periods = max_periods
        if samples_per_period is not None:
            request.options.samples_per_period = samples_per_period
        try:
            response = self._stub.SteadyState(request, timeout=self.timeout_s)
        except grpc.RpcError as error:
            raise _error_from(error) from None
        result = _metrics_dict(response.outcome, response.periods_to_converge,
                               response.multiplicity, response.poincare_points, response.metrics)
        result.update({
            "message": response.message,
            "cache_key": response.cache_key,
            "cache_hit": response.cache_hit,
            "half_backlash_m": response.model.half_backlash_m,
            "period_s": response.model.period_s,
            "load_ratio": response.model.load_ratio,
            "damping": _enum_name(pb.DampingLaw, response.model.damping, "DAMPING_LAW_"),
        })
        if include_orbit:
            result["orbit"] = _columns(response.orbit)
        return result

    def simulate(self, t_end_s, sample_dt_s=0.0, sample_times_s=(), events=True, **params):
        """A time history: numpy arrays t_s, x_m, v_m_s, a_m_s2, damping_force_n,
        stiffness_force_n, region, plus "events" (list of dicts) and "summary" (dict)."""
        request = pb.SimulateRequest(model=model_spec(**params), t_end_s=t_end_s,
                                     sample_dt_s=sample_dt_s,
                                     sample_times_s=list(sample_times_s),
                                     omit_events=not events)
        chunks = {name: [] for name in _SAMPLE_COLUMNS}
        event_list, summary, header = [], None, None
        try:
            for message in self._stub.Simulate(request):
                kind = message.WhichOneof("payload")
                if kind == "header":
                    header = message.header
                elif kind == "chunk":
                    for name, array in _columns(message.chunk.samples).items():
                        chunks[name].append(array)
                    event_list += [{
                        "t_s": e.t_s,
                        "side": _enum_name(pb.ContactSide, e.side, "CONTACT_SIDE_"),
                        "enter": e.enter,
                        "v_m_s": e.v_m_s,
                    } for e in message.chunk.events]
                elif kind == "summary":
                    summary = message.summary
        except grpc.RpcError as error:
            raise _error_from(error) from None
        result = {name: (np.concatenate(parts) if parts else np.empty(0))
                  for name, parts in chunks.items()}
        result["events"] = event_list
        result["cache_key"] = header.cache_key if header else ""
        result["summary"] = {
            "outcome": _enum_name(pb.RunOutcome, summary.outcome, "RUN_OUTCOME_"),
            "message": summary.message,
            "t_reached_s": summary.t_reached_s,
            "samples": summary.samples,
            "final_x_m": summary.final_state.x_m,
            "final_v_m_s": summary.final_state.v_m_s,
        } if summary else None
        return result

    def describe(self):
        try:
            return self._stub.Describe(pb.DescribeRequest(), timeout=self.timeout_s)
        except grpc.RpcError as error:
            raise _error_from(error) from None
