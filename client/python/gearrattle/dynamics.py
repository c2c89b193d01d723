"""The nonlinear-dynamics calls of Client: periodic orbits by shooting, continuation of
a branch with its bifurcations, Lyapunov exponents and bifurcation diagrams.

Each returns what the matching CLI command prints with --json (the same keys, built by
the same flattening rules), plus numpy arrays where a result is a list of numbers:

    with Client() as c:
        branch = c.continuation("frequency_hz", 2000, 9000, damping="linear", load_ratio=5)
        branch["value"], branch["stable"], branch["event"]      # arrays, in branch order
        c.lyapunov(frequency_hz=1000, load_ratio=0.3)["verdict"]  # 'chaotic'
        diagram = c.bifurcation_arrays("frequency_hz", from_=2000, to=4000, steps=101)
        diagram["strobe_x_m"]                                   # (values, M) array
"""

import grpc
import numpy as np

from gearrattle import model as model_inputs
from gearrattle import results, schema
from gearrattle._stubs import pb
from gearrattle.errors import error_from_rpc, raise_as_gearrattle_error
from gearrattle.flat_json import add_flat_fields, flat_fields

_DIRECTIONS = {"up": pb.DIAGRAM_DIRECTION_UP, "down": pb.DIAGRAM_DIRECTION_DOWN,
               "both": pb.DIAGRAM_DIRECTION_BOTH}


def multipliers_array(pairs):
    """[[re, im], ...] -> a complex numpy array."""
    return np.asarray([complex(re, im) for re, im in pairs], dtype=np.complex128)


def branch_point(point, name):
    """A BranchPoint as the dict of its `gearrattle continue --json` line."""
    result = add_flat_fields(point, {})
    result[name] = point.value
    result["parameter"] = name
    result["event"] = (None if point.event == pb.BRANCH_EVENT_NONE else
                       schema.choice_name(pb.BranchEvent.DESCRIPTOR.values_by_number[point.event]))
    return result


def attractor(result_message):
    """An AttractorResult as the dict of `gearrattle lyapunov --json` (without the
    request's keys), with numpy arrays for the exponents and strobe points."""
    result = flat_fields(result_message)
    if result_message.verdict != pb.ATTRACTOR_VERDICT_PERIODIC:
        result["multiplicity"] = None
    exponents = list(result_message.exponents)
    result["lyapunov_max"] = exponents[0] if exponents else None
    for key in ("exponents", "exponent_uncertainty", "strobe_x_m", "strobe_v_m_s"):
        result[key] = np.asarray(result[key], dtype=np.float64)
    return result


def diagram_point(point, name, describe=None):
    """A DiagramPoint as the dict of its `gearrattle bifurcation --json` line; a system's
    with describe=system_attractor."""
    result = {"index": point.index, "value_index": point.value_index, "parameter": name,
              name: point.value, "value": point.value,
              "direction": schema.choice_name(
                  pb.DiagramDirection.DESCRIPTOR.values_by_number[point.direction]),
              "valid": not point.HasField("invalid")}
    if point.HasField("invalid"):
        result["violations"] = [flat_fields(v) for v in point.invalid.violations]
        return result
    result.update((describe or attractor)(point.result))
    result["cache_key"] = point.cache_key
    result["cache_hit"] = point.cache_hit
    return result


def system_attractor(r):
    """A system's AttractorResult as the dict of `lyapunov --system F --json`'s keys."""
    return {"outcome": schema.choice_name(pb.RunOutcome.DESCRIPTOR.values_by_number[r.outcome]),
            "message": r.message,
            "exponents": np.asarray(r.exponents, dtype=np.float64),
            "exponent_uncertainty": np.asarray(r.exponent_uncertainty, dtype=np.float64),
            "verdict": schema.choice_name(pb.AttractorVerdict.DESCRIPTOR.values_by_number[r.verdict]),
            "multiplicity": r.multiplicity, "periods_averaged": r.periods_averaged,
            "final_state": list(r.final_system_state),
            "strobe_states": np.asarray([list(row.values) for row in r.system_strobe_states],
                                        dtype=np.float64),
            "wall_time_s": r.wall_time_s}


def _streamed(call):
    """Iterates a server stream, turning its errors into GearRattleError and cancelling
    it when the caller stops early."""
    stream = raise_as_gearrattle_error(call)
    try:
        yield from stream
    except grpc.RpcError as error:
        raise error_from_rpc(error) from error
    finally:
        stream.cancel()


class DynamicsCalls:
    """Mixed into Client (which provides _stub and timeout_s)."""

    def periodic_orbit(self, include_orbit=False, system=None, **inputs):
        """A periodic orbit by shooting from the guess x0_m/v0_m_s (stable or not): the
        keys of `gearrattle orbit --json`, and "multipliers" as a complex array.
        Shooting options (multiplicity, max_iterations, shooting_tolerance,
        samples_per_period) are keyword arguments like the model inputs.

        system: a gearrattle.System (or its dict), its initial_state the guess: the keys
        of `orbit --system F --json`."""
        if system is not None:
            from gearrattle.system import steady_system_result, system_request_parts
            spec, system = system_request_parts(system, inputs, schema.SHOOTING_CALL)
            request = pb.PeriodicOrbitRequest(system=spec,
                                              options=model_inputs.shooting_options(**inputs))
            response = raise_as_gearrattle_error(
                lambda: self._stub.PeriodicOrbit(request, timeout=self.timeout_s))
            return steady_system_result(response, system)
        request = pb.PeriodicOrbitRequest(
            model=model_inputs.model_spec_for(schema.SHOOTING_CALL, **inputs),
            options=model_inputs.shooting_options(**inputs), include_orbit=include_orbit)
        response = raise_as_gearrattle_error(
            lambda: self._stub.PeriodicOrbit(request, timeout=self.timeout_s))
        result = flat_fields(response.result)
        result.update({"cache_key": response.cache_key, "cache_hit": response.cache_hit,
                       "resolved": flat_fields(response.model),
                       "multipliers": multipliers_array(result["floquet_multipliers"])})
        if include_orbit:
            result["orbit"] = results.sample_columns(response.orbit.samples)
        return result

    def continuation_points(self, param, from_, to, max_points=None, initial_step=None,
                            max_step=None, min_step=None, timeout_s=None, system=None, **inputs):
        """Yields the branch points (dicts with the keys of `gearrattle continue --json`)
        in branch order, then, last, {"summary": {...}} (end, message, points, ...).

        system: a gearrattle.System (or its dict) instead of the gear pair; param is then
        frequency_hz, excitation_scale or a path ("clearances[stop].upper",
        "stiffness[0][1]", docs/systems.md), and the points have the keys of `continue
        --system F --json`."""
        from gearrattle.system import (is_system_parameter_path, system_branch_point,
                                       system_request_parts)
        if system is not None:
            spec, _ = system_request_parts(system, inputs)
            request = pb.ContinueRequest(system=spec,
                                         options=model_inputs.steady_options(**inputs))
        else:
            request = pb.ContinueRequest(model=model_inputs.model_spec(**inputs),
                                         options=model_inputs.steady_options(**inputs))
        c = request.continuation
        if system is not None and is_system_parameter_path(param):
            c.system_parameter = param
        else:
            c.parameter = schema.sweep_parameter(param)
        c.start, c.stop = float(from_), float(to)
        for field, value in (("max_points", max_points), ("initial_step", initial_step),
                             ("max_step", max_step), ("min_step", min_step)):
            if value is not None:
                setattr(c, field, value)
        name = c.system_parameter or schema.sweep_parameter_name(c.parameter)
        for message in _streamed(lambda: self._stub.Continue(request, timeout=timeout_s)):
            if message.HasField("point") and system is not None:
                yield system_branch_point(message.point, name)
            elif message.HasField("point"):
                yield branch_point(message.point, name)
            elif message.HasField("summary"):
                yield {"summary": flat_fields(message.summary)}

    def continuation(self, param, from_, to, **kwargs):
        """The whole branch as numpy arrays in branch order (the scalar keys of
        continuation_points; "event" holds '' for ordinary points), plus
        "floquet_multipliers" as an (n, 2) complex array and "summary".

        With system=...: "value", "stable", "multiplicity" as arrays, "event" as a list,
        "points" (every point's dict) and "summary"."""
        points, summary = [], None
        for item in self.continuation_points(param, from_, to, **kwargs):
            if "summary" in item:
                summary = item["summary"]
            else:
                points.append(item)
        if kwargs.get("system") is not None:
            return {"value": np.asarray([p["value"] for p in points]),
                    "stable": np.asarray([p["stable"] for p in points]),
                    "multiplicity": np.asarray([p["multiplicity"] for p in points]),
                    "event": [p["event"] or "" for p in points],
                    "points": points, "summary": summary}
        arrays = results.collect_sweep(points)
        arrays["floquet_multipliers"] = np.asarray(
            [multipliers_array(p["floquet_multipliers"]) if p["floquet_multipliers"] else
             np.full(2, np.nan, dtype=np.complex128) for p in points], dtype=np.complex128)
        arrays["summary"] = summary
        return arrays

    def lyapunov(self, system=None, **inputs):
        """The exponents (a numpy array, 1/s), verdict, multiplicity (None unless
        periodic), contact fraction and strobe points of the attractor: the keys of
        `gearrattle lyapunov --json`. Options: transient_periods, periods,
        strobe_points, max_multiplicity.

        system: a gearrattle.System (or its dict) instead of the gear pair: all 2N
        exponents, with the keys of `lyapunov --system F --json`."""
        if system is not None:
            return self._system_lyapunov(system, inputs)
        request = pb.LyapunovRequest(
            model=model_inputs.model_spec_for(schema.LYAPUNOV_CALL, **inputs),
            options=model_inputs.lyapunov_options(**inputs))
        response = raise_as_gearrattle_error(
            lambda: self._stub.Lyapunov(request, timeout=self.timeout_s))
        result = attractor(response.result)
        result.update({"cache_key": response.cache_key, "cache_hit": response.cache_hit,
                       "resolved": flat_fields(response.model)})
        return result

    def _system_lyapunov(self, system, inputs):
        from gearrattle.system import system_request_parts  # the CLI's --system rules
        spec, system = system_request_parts(system, inputs, schema.LYAPUNOV_CALL)
        request = pb.LyapunovRequest(system=spec, options=model_inputs.lyapunov_options(**inputs))
        response = raise_as_gearrattle_error(
            lambda: self._stub.Lyapunov(request, timeout=self.timeout_s))
        result = system_attractor(response.result)
        result.update({"cache_key": response.cache_key, "cache_hit": response.cache_hit,
                       "system": system.to_dict()})
        return result

    def bifurcation(self, param, values=None, from_=None, to=None, steps=None,
                    direction="up", timeout_s=None, system=None, **inputs):
        """Yields one dict per value as the server computes them (keys of `gearrattle
        bifurcation --json`, strobe points as arrays): the up pass first.

        system: a gearrattle.System (or its dict) instead of the gear pair; param is then
        frequency_hz, excitation_scale or a path ("clearances[stop].stiffness"), and the
        dicts have the keys of `bifurcation --system F --json` (strobe_states: an
        (M, 2N) array)."""
        from gearrattle.system import is_system_parameter_path, system_request_parts
        if direction not in _DIRECTIONS:
            raise ValueError(f"direction = {direction!r} is not one of: {', '.join(_DIRECTIONS)}")
        if system is not None:
            spec, _ = system_request_parts(system, inputs, schema.LYAPUNOV_CALL)
            request = pb.BifurcationRequest(system=spec, options=model_inputs.lyapunov_options(**inputs),
                                            direction=_DIRECTIONS[direction])
        else:
            request = pb.BifurcationRequest(
                model=model_inputs.model_spec_for(schema.LYAPUNOV_CALL, **inputs),
                options=model_inputs.lyapunov_options(**inputs), direction=_DIRECTIONS[direction])
        from gearrattle.client import _fill_axis  # one axis builder for sweep and diagram
        _fill_axis(request.axis, param, values, from_, to, steps, "values",
                   path=system is not None and is_system_parameter_path(param))
        name = request.axis.system_parameter or schema.sweep_parameter_name(request.axis.parameter)
        for point in _streamed(lambda: self._stub.Bifurcation(request, timeout=timeout_s)):
            yield diagram_point(point, name, system_attractor if system is not None else None)

    def bifurcation_arrays(self, *args, **kwargs):
        """bifurcation(...) as numpy arrays in streaming order, with "strobe_x_m" and
        "strobe_v_m_s" as (values, M) arrays (NaN rows for rejected values)."""
        points = list(self.bifurcation(*args, **kwargs))
        arrays = results.collect_sweep(points)
        width = max((len(p.get("strobe_x_m", ())) for p in points), default=0)
        for key in ("strobe_x_m", "strobe_v_m_s"):
            table = np.full((len(points), width), np.nan)
            for row, point in enumerate(sorted(points, key=lambda p: p["index"])):
                strobe = point.get(key, ())
                table[row, :len(strobe)] = strobe
            arrays[key] = table
        return arrays
