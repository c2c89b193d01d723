"""Client(address): the GearRattle service for numpy users.

    from gearrattle import Client
    with Client("127.0.0.1:50051") as client:
        s = client.steady(load_ratio=0.996, damping="linear")   # steady --json keys
        run = client.simulate(t_end=0.05, sample_dt=1e-5)         # numpy columns t_s, x_m, ...
        points = list(client.sweep("load_ratio", from_=0.3, to=1.2, steps=91))
        branch = client.continuation("frequency_hz", 2000, 9000, damping="linear", load_ratio=5)

Model inputs are keyword arguments named like the CLI's flags (gearrattle.model).
"""

import os

import grpc

from gearrattle import model as model_inputs
from gearrattle import results, schema
from gearrattle.channel import open_channel, read_token
from gearrattle.driveline import Driveline, driveline_result, driveline_sweep_point
from gearrattle.dynamics import DynamicsCalls
from gearrattle._stubs import health_pb2, pb, pb_grpc
from gearrattle.errors import GearRattleError, error_from_rpc, raise_as_gearrattle_error
from gearrattle.flat_json import add_flat_fields, flat_fields
from gearrattle.system import (is_system_parameter_path, steady_system_result, system_request_parts,
                               system_simulation_result, system_sweep_point)

DEFAULT_ADDRESS = "127.0.0.1:50051"
_CONTINUATION = {"none": pb.CONTINUATION_NONE, "forward": pb.CONTINUATION_FORWARD,
                 "backward": pb.CONTINUATION_BACKWARD}
# The CLI's unary deadline; streams (simulate, sweep) run without one unless asked.
DEFAULT_TIMEOUT_S = 60.0


class Client(DynamicsCalls):
    """One channel to a gearrattle-server.

    The dynamics calls (periodic_orbit, continuation, lyapunov, bifurcation) are
    gearrattle.dynamics's.

    address: any gRPC target (HOST:PORT, `ipv4:A:P,B:Q`, `dns:///name:port`; several
    addresses are used round robin), default $GEARRATTLE_SERVER or 127.0.0.1:50051.
    timeout_s: the deadline of unary calls (steady, describe, health); simulate and sweep
    take their own. tls, tls_ca, token, token_file: as the CLI's --tls, --tls-ca,
    --token-file (token defaults to $GEARRATTLE_TOKEN); see gearrattle.channel.
    """

    def __init__(self, address=None, timeout_s=DEFAULT_TIMEOUT_S, tls=False, tls_ca=None,
                 token=None, token_file=None):
        self.address = address or os.environ.get("GEARRATTLE_SERVER") or DEFAULT_ADDRESS
        self.timeout_s = timeout_s
        self._channel = open_channel(self.address, tls=tls, tls_ca=tls_ca,
                                     token=read_token(token, token_file))
        self._stub = pb_grpc.GearRattleStub(self._channel)
        self._health_check = self._channel.unary_unary(
            "/grpc.health.v1.Health/Check",
            request_serializer=health_pb2.HealthCheckRequest.SerializeToString,
            response_deserializer=health_pb2.HealthCheckResponse.FromString)
        self._defaults = None
        self._loose_gear_defaults = None

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc_info):
        self.close()

    # -- Describe and health -------------------------------------------------------

    def describe(self):
        """The server's versions, limits, defaults (as params), sweep parameters, ... as a
        dict with the keys of `gearrattle describe --json`."""
        response = raise_as_gearrattle_error(
            lambda: self._stub.Describe(pb.DescribeRequest(), timeout=self.timeout_s))
        self._defaults = response.defaults
        self._loose_gear_defaults = response.loose_gear_defaults
        return {
            "server_version": response.server_version,
            "model_version": response.model_version,
            "solver_version": response.solver_version,
            "sundials_version": response.sundials_version,
            "grpc_version": response.grpc_version,
            "build": response.build,
            "cache_backend": response.cache_backend,
            "limits": flat_fields(response.limits),
            "workers": response.workers,
            "queue_capacity": response.queue_capacity,
            "steady_defaults": flat_fields(response.steady_defaults),
            "sweep_parameters": list(response.sweep_parameters),
            "defaults": model_inputs.params_from_spec(response.defaults),
        }

    def health(self, service=""):
        """grpc.health.v1 Check: 'SERVING', 'NOT_SERVING', ... ('' asks about the server).
        An unreachable server raises GearRattleError with code UNAVAILABLE."""
        response = raise_as_gearrattle_error(lambda: self._health_check(
            health_pb2.HealthCheckRequest(service=service), timeout=self.timeout_s))
        return health_pb2.HealthCheckResponse.ServingStatus.Name(response.status)

    def _server_defaults(self):
        if self._defaults is None:
            self.describe()
        return self._defaults

    def _params(self, spec, options):
        merged = model_inputs.merged_over_defaults(self._server_defaults(), spec,
                                                   self._loose_gear_defaults)
        return model_inputs.params_from_spec(merged, options)

    # -- SteadyState ---------------------------------------------------------------

    def steady(self, include_orbit=False, system=None, **inputs):
        """One steady orbit: a dict with the keys of `gearrattle steady --json` (numbers in
        SI), plus

        - "x_envelope", "a_envelope": the orbit's local extrema in time order, as arrays
          t_s, value, is_maximum (the paper's figs. 5 and 8);
        - with include_orbit: "orbit", the samples of one steady orbit as numpy columns
          keyed like the simulate CSV (times from the orbit start, samples_per_period per
          forcing period, server default 2048), and "orbit_events".

        Steady-state options (max_periods, max_multiplicity, samples_per_period, ...) are
        keyword arguments like the model inputs, as with the CLI's flags.

        system: a gearrattle.System (or its dict) instead of the gear pair; the answer then
        has the keys of `steady --system F --json`. Of the model inputs only frequency_hz
        and the solver's (solver, rtol, atol_m) apply to it, as with the CLI.
        """
        if system is not None:
            return self._steady_system(system, inputs)
        spec = model_inputs.model_spec(**inputs)
        options = model_inputs.steady_options(**inputs)
        request = pb.SteadyStateRequest(model=spec, options=options,
                                        include_orbit=include_orbit)
        response = raise_as_gearrattle_error(
            lambda: self._stub.SteadyState(request, timeout=self.timeout_s))
        result = flat_fields(response.result)
        result.update({
            "cache_key": response.cache_key,
            "cache_hit": response.cache_hit,
            "resolved": flat_fields(response.model),
            "params": self._params(spec, options),
            "x_envelope": results.envelope_arrays(response.orbit.x_envelope),
            "a_envelope": results.envelope_arrays(response.orbit.a_envelope),
        })
        if include_orbit:
            result["orbit"] = results.sample_columns(response.orbit.samples)
            result["orbit_events"] = results.events_list(response.orbit.events)
        return result

    def _steady_system(self, system, inputs):
        spec, system = system_request_parts(system, inputs)
        request = pb.SteadyStateRequest(system=spec,
                                        options=model_inputs.steady_options(**inputs))
        response = raise_as_gearrattle_error(
            lambda: self._stub.SteadyState(request, timeout=self.timeout_s))
        return steady_system_result(response, system)

    def driveline(self, driveline, **inputs):
        """A driveline's steady state (docs/drivelines.md): a dict with the keys of
        `gearrattle driveline --json` ("driveline": the contacts, bodies and powers;
        "system_result"; "resolved_system"). driveline: a gearrattle.Driveline, its dict or
        a file's path. Steady options (max_periods, average_periods, ...) are keyword
        arguments as with steady()."""
        request = pb.SteadyStateRequest(driveline=Driveline.of(driveline).to_spec(),
                                        options=model_inputs.steady_options(**inputs))
        response = raise_as_gearrattle_error(
            lambda: self._stub.SteadyState(request, timeout=self.timeout_s))
        return driveline_result(response)

    def driveline_sweep(self, driveline, param, values=None, from_=None, to=None, steps=11,
                        continuation="none", timeout_s=None, **inputs):
        """One Sweep of a driveline over a path in it (docs/drivelines.md: "speed_rpm",
        "excitation_scale", "bodies[I].drag_torque_nm", "couplings[I].drive_stages[J].
        stiffness_nm_per_rad", ...): the points in index order, each a dict as
        `driveline --sweep P --json` prints it ("value", "outcome", "driveline", ...; an
        "invalid" list of violations for a value the driveline rejects)."""
        request = pb.SweepRequest(driveline=Driveline.of(driveline).to_spec(),
                                  options=model_inputs.steady_options(**inputs))
        request.inner.system_parameter = param
        if values is not None:
            request.inner.values.extend(values)
        else:
            request.inner.range.start, request.inner.range.stop = from_, to
            request.inner.range.steps = steps
        request.continuation = {"none": pb.CONTINUATION_NONE, "forward": pb.CONTINUATION_FORWARD,
                                "backward": pb.CONTINUATION_BACKWARD}[continuation]

        def run():
            return list(self._stub.Sweep(request, timeout=timeout_s or self.timeout_s))

        points = raise_as_gearrattle_error(run)
        return [driveline_sweep_point(p) for p in sorted(points, key=lambda p: p.index)]

    # -- Simulate --------------------------------------------------------------------

    def simulate(self, t_end, sample_dt=None, times=None, events=True, chunk_samples=None,
                 timeout_s=None, system=None, ramp_to_frequency_hz=None, **inputs):
        """A time history over [0, t_end] s, assembled from the streamed chunks: a dict of
        numpy arrays keyed like the CSV of `gearrattle simulate` (t_s, x_m, v_m_s, a_m_s2,
        damping_force_n, stiffness_force_n, region), plus "events" (list of dicts t_s,
        side, transition, v_m_s, as the --events CSV), "resolved", "cache_key" and
        "summary" (outcome, message, t_reached_s, final_x_m, final_v_m_s, samples, events,
        statistics, wall_time_s).

        sample_dt: a sample every sample_dt s from t = 0; times: samples at these times
        (ascending); give one of them, as with the CLI's --sample-dt / --times. A run that
        does not complete (solver failure, cancelled) raises GearRattleError.

        system: a gearrattle.System (or its dict) instead of the gear pair; the result then
        holds "t" (S), "q", "v", "a" (S x N arrays, the columns in the order of
        "coordinates"), "contact" (S x E: +1 upper stop, -1 lower, 0 between, columns as
        "clearances"), "events" (dicts t, clearance, stop, transition, gap_rate, as the
        CLI's --events CSV) and "summary" with "final_state" (q then q').
        """
        if (sample_dt is None) == (times is None):
            raise TypeError("give sample_dt (samples every S seconds) or times=[t1, t2, ...]")
        if system is not None:
            spec, _ = system_request_parts(system, inputs)
            request = pb.SimulateRequest(system=spec, t_end_s=float(t_end),
                                         omit_events=not events)
        else:
            request = pb.SimulateRequest(model=model_inputs.model_spec(**inputs),
                                         t_end_s=float(t_end), omit_events=not events)
        if sample_dt is not None:
            request.sample_dt_s = float(sample_dt)
        if times is not None:
            request.sample_times_s.extend(float(t) for t in times)
        if chunk_samples is not None:
            request.chunk_samples = int(chunk_samples)
        if ramp_to_frequency_hz is not None:  # a run-up (docs/rattle.md, "Run-ups")
            request.ramp_to_frequency_hz = float(ramp_to_frequency_hz)

        def run():
            chunks, event_list, header, summary = [], [], None, None
            for message in self._stub.Simulate(request, timeout=timeout_s):
                kind = message.WhichOneof("payload")
                if kind == "header":
                    header = message.header
                elif kind == "chunk" and system is not None:
                    chunks.append(message.chunk)
                elif kind == "chunk":
                    chunks.append(results.sample_columns(message.chunk.samples))
                    event_list += results.events_list(message.chunk.events)
                elif kind == "summary":
                    summary = message.summary
            return chunks, event_list, header, summary

        chunks, event_list, header, summary = raise_as_gearrattle_error(run)
        if summary is None:
            raise GearRattleError(grpc.StatusCode.INTERNAL,
                                  "the Simulate stream ended without a summary")
        outcome = results.enum_name(pb.RunOutcome, summary.outcome, "RUN_OUTCOME_")
        if summary.outcome != pb.RUN_OUTCOME_COMPLETED:
            raise GearRattleError(grpc.StatusCode.INTERNAL,
                                  f"the run did not complete ({outcome}): {summary.message}")
        if system is not None:
            return system_simulation_result(header, chunks, summary, outcome)
        result = results.concatenated_columns(chunks)
        result["events"] = event_list
        result["cache_key"] = header.cache_key if header is not None else ""
        result["resolved"] = flat_fields(header.model) if header is not None else None
        result["summary"] = {
            "outcome": outcome,
            "message": summary.message,
            "t_reached_s": summary.t_reached_s,
            "final_x_m": summary.final_state.x_m,
            "final_v_m_s": summary.final_state.v_m_s,
            "samples": summary.samples,
            "events": summary.events,
            "statistics": flat_fields(summary.statistics),
            "wall_time_s": summary.wall_time_s,
        }
        return result

    # -- Spectrum --------------------------------------------------------------------

    def spectrum(self, max_order=None, spectrum_samples=None, spectrum_periods=None,
                 segment_periods=None, timeout_s=None, **inputs):
        """The spectrum of the model's steady motion (`gearrattle spectrum --json`): the
        exact order spectrum of a periodic orbit (basis "orders") or Welch's estimate of
        motion that never settles (basis "welch", with its window, resolution_hz and
        segments); "frequency_hz", "order", "acceleration_m_s2" and "mesh_force_n" as
        numpy arrays (amplitudes; the mean at 0)."""
        import numpy as np
        request = pb.SpectrumRequest(model=model_inputs.model_spec(**inputs),
                                     options=model_inputs.steady_options(**inputs))
        for field, value in (("max_order", max_order), ("samples_per_period", spectrum_samples),
                             ("periods", spectrum_periods), ("segment_periods", segment_periods)):
            if value is not None:
                setattr(request.spectrum, field, int(value))
        r = raise_as_gearrattle_error(lambda: self._stub.Spectrum(request, timeout=timeout_s))
        lines = r.lines
        return {
            "outcome": results.enum_name(pb.SteadyOutcome, r.outcome, "STEADY_OUTCOME_"),
            "message": r.message, "multiplicity": r.multiplicity,
            "basis": results.enum_name(pb.SpectrumBasis, r.basis, "SPECTRUM_BASIS_"),
            "window": r.window, "resolution_hz": r.resolution_hz, "segments": r.segments,
            "frequency_hz": np.asarray([x.frequency_hz for x in lines]),
            "order": np.asarray([x.order for x in lines]),
            "acceleration_m_s2": np.asarray([x.acceleration_m_s2 for x in lines]),
            "mesh_force_n": np.asarray([x.mesh_force_n for x in lines]),
            "wall_time_s": r.wall_time_s, "resolved": flat_fields(r.model),
        }

    # -- Sweep -----------------------------------------------------------------------

    def sweep(self, param, values=None, from_=None, to=None, steps=None, outer_param=None,
              outer_values=None, outer_from=None, outer_to=None, outer_steps=None,
              continuation="none", timeout_s=None, system=None, **inputs):
        """Steady states over a 1-D or 2-D grid: yields one dict per point as the server
        finishes it (any order; "index" = outer_index * len(inner) + inner_index), with
        the keys of a `gearrattle sweep --json` line. collect_sweep() turns them into
        arrays in index order.

        param: the axis (server names as `describe()["sweep_parameters"]`, or any name of
        the input it sets: alpha, mean_force, mesh_stiffness, ...); values=[...] or
        from_/to/steps as the CLI's --values or --from/--to/--steps (the server lays the
        range out). A point whose inputs the server rejects comes with "valid": False and
        its "violations"; a rejected request raises GearRattleError.

        system: a gearrattle.System (or its dict) instead of the gear pair: one or two
        axes, each frequency_hz, excitation_scale or a path ("clearances[stop].stiffness",
        "mass[0][1]", or a coordinate's start "initial_state.q[0]" / "initial_state.v[q1]":
        two starts make a basin of attraction; docs/systems.md), the points in any order
        as for the gear pair; each dict has the keys of a `sweep --system F --json` line.
        """
        if continuation not in _CONTINUATION:
            raise ValueError(f"continuation = {continuation!r} is not one of: "
                             f"{', '.join(_CONTINUATION)}")
        options = model_inputs.steady_options(**inputs)
        if system is not None:
            spec, _ = system_request_parts(system, inputs)
            request = pb.SweepRequest(system=spec, options=options,
                                      continuation=_CONTINUATION[continuation])
        else:
            request = pb.SweepRequest(model=model_inputs.model_spec(**inputs), options=options,
                                      continuation=_CONTINUATION[continuation])
        _fill_axis(request.inner, param, values, from_, to, steps, "values",
                   path=system is not None and is_system_parameter_path(param))
        if outer_param is not None:
            _fill_axis(request.outer, outer_param, outer_values, outer_from, outer_to,
                       outer_steps, "outer_values",
                       path=system is not None and is_system_parameter_path(outer_param))
        elif (outer_values, outer_from, outer_to, outer_steps) != (None,) * 4:
            raise TypeError("outer_values/outer_from/outer_to/outer_steps need outer_param")
        defaults = None if system is not None else self._server_defaults()
        name = request.inner.system_parameter or schema.sweep_parameter_name(request.inner.parameter)
        outer_name = None
        if _has_outer_axis(request):
            outer_name = (request.outer.system_parameter or
                          schema.sweep_parameter_name(request.outer.parameter))

        stream = raise_as_gearrattle_error(lambda: self._stub.Sweep(request, timeout=timeout_s))
        try:
            for point in stream:
                if system is not None:
                    yield system_sweep_point(point, name, outer_name)
                else:
                    yield sweep_point(point, request, defaults, self._loose_gear_defaults)
        except grpc.RpcError as error:
            raise error_from_rpc(error) from error
        finally:
            stream.cancel()  # a caller that stops iterating early stops the server's work

    def sweep_arrays(self, *args, **kwargs):
        """sweep(...) collected into one dict of numpy arrays in index order."""
        return results.collect_sweep(self.sweep(*args, **kwargs))

    # -- Gearbox -------------------------------------------------------------------

    def gearbox(self, gears, common=None, timeout_s=None):
        """Loose gears on one excited shaft: yields one dict per gear as the server finishes
        it (the keys of a `gearrattle gearbox --json` line: "index", "name", "valid", the
        steady keys, "params"), then the totals with "total": True.

        gears: a list of dicts, each a "name" and the gear's inputs (flag-named, as
        steady()'s keyword arguments); common: inputs every gear shares (the shaft, its
        acceleration harmonics) and the steady options, which hold for all gears. The
        same layout as the CLI's --file (examples/gearbox/).
        """
        common = dict(common or {})
        model_common, options_common = model_inputs.split_inputs(common)
        request = pb.GearboxRequest(options=model_inputs.steady_options(**options_common))
        for i, gear in enumerate(gears):
            own = {k: v for k, v in gear.items() if k != "name"}
            _, own_options = model_inputs.split_inputs(own)
            if own_options:
                raise TypeError(f"gears[{i}]: steady options ({', '.join(own_options)}) hold "
                                "for the whole gearbox; give them in common")
            request.gears.add(name=gear.get("name", ""),
                              model=model_inputs.model_spec(**{**model_common, **own}))
        self._server_defaults()
        stream = raise_as_gearrattle_error(lambda: self._stub.Gearbox(request, timeout=timeout_s))
        try:
            for message in stream:
                if message.HasField("total"):
                    yield {"total": True, **flat_fields(message.total)}
                    continue
                yield self._gear_result(message.gear, request)
        except grpc.RpcError as error:
            raise error_from_rpc(error) from error
        finally:
            stream.cancel()

    def gearbox_file(self, path, timeout_s=None):
        """gearbox() from a JSON file laid out as the CLI's --file."""
        import json
        with open(path, encoding="utf-8") as f:
            layout = json.load(f)
        return self.gearbox(layout["gears"], layout.get("common"), timeout_s=timeout_s)

    def _gear_result(self, gear, request):
        result = {"index": gear.index, "name": gear.name}
        add_answer(gear, result)
        if not gear.HasField("invalid"):
            result["resolved"] = flat_fields(gear.model)
        result["params"] = self._params(request.gears[gear.index].model, request.options)
        return result


def _fill_axis(axis, name, values, from_, to, steps, values_name, path=False):
    """One axis of a SweepRequest: a list, or a range for the server to lay out; `name`
    a system's parameter path when `path`."""
    ranged = (from_, to, steps) != (None, None, None)
    if values is not None and ranged:
        raise TypeError(f"give {values_name} or from_/to/steps, not both")
    if path:
        axis.system_parameter = name
    else:
        axis.parameter = schema.sweep_parameter(name)
    if values is not None:
        axis.values.extend(float(v) for v in values)
        return
    if None in (from_, to, steps):
        raise TypeError(f"give {values_name}=[...] or all of from_, to and steps")
    if int(steps) != steps or steps < 1:
        raise ValueError(f"steps = {steps} is outside the allowed range [1, server limit]")
    axis.range.start, axis.range.stop, axis.range.steps = float(from_), float(to), int(steps)


def _has_outer_axis(request):
    outer = request.outer
    return (outer.parameter != 0 or len(outer.values) > 0 or outer.HasField("range") or
            bool(outer.system_parameter))


def add_answer(message, result):
    """A streamed steady answer (a SweepPoint, a GearResult) into result: "valid", then
    the result's keys with cache_key and cache_hit, or the "violations"."""
    result["valid"] = not message.HasField("invalid")
    if message.HasField("invalid"):
        result["violations"] = [flat_fields(v) for v in message.invalid.violations]
        return
    add_flat_fields(message.result, result)
    result["cache_key"] = message.cache_key
    result["cache_hit"] = message.cache_hit


def sweep_point(point, request, defaults, loose_gear_defaults=None):
    """A SweepPoint as the dict of its `gearrattle sweep --json` line (the CLI's
    json_output.cc SweepPointToJson builds the same)."""
    inner_name = schema.sweep_parameter_name(request.inner.parameter)
    result = {"index": point.index, "inner_index": point.inner_index,
              "outer_index": point.outer_index, "parameter": inner_name,
              inner_name: point.inner_value, "value": point.inner_value}
    two_d = _has_outer_axis(request)
    if two_d:
        outer_name = schema.sweep_parameter_name(request.outer.parameter)
        result.update({"outer_parameter": outer_name, outer_name: point.outer_value,
                       "outer_value": point.outer_value})
    add_answer(point, result)
    spec = model_inputs.with_sweep_value(request.model, request.inner.parameter,
                                         point.inner_value)
    if two_d:
        spec = model_inputs.with_sweep_value(spec, request.outer.parameter, point.outer_value)
    result["params"] = model_inputs.params_from_spec(
        model_inputs.merged_over_defaults(defaults, spec, loose_gear_defaults), request.options)
    if request.continuation != pb.CONTINUATION_NONE:
        result["continuation"] = ("forward" if request.continuation ==
                                  pb.CONTINUATION_FORWARD else "backward")
    return result


collect_sweep = results.collect_sweep
__all__ = ["Client", "GearRattleError", "collect_sweep", "sweep_point", "DEFAULT_ADDRESS"]

