"""System: a coupled system of N coordinates with clearance elements (docs/systems.md).

    from gearrattle import Client, System
    system = System.from_file("examples/systems/nlvib_two_dof.json")
    with Client() as client:
        s = client.steady(system=system)        # the keys of `steady --system F --json`
        print(s["multiplicity"], s["coordinates"][1]["fourier_amplitudes"][1])

The file format and the dict are the CLI's (client/cli/system_file.h):
{"coordinates", "mass", "stiffness", "damping", "clearances", "forcing", "initial_state"};
matrices are lists of rows. Units are the user's, consistent. Every rule about the values
(sizes, symmetry, definiteness, stops) is the server's: a bad system raises
GearRattleError with code INVALID_ARGUMENT naming the field ("system.mass[1].values[0]").
"""

import copy
import json
from dataclasses import dataclass, field

from gearrattle._stubs import pb

_KEYS = ("coordinates", "mass", "stiffness", "damping", "clearances", "forcing",
         "initial_state")
_CLEARANCE_KEYS = ("name", "direction", "upper", "lower", "stiffness", "damping")
_FORCING_KEYS = ("frequency_hz", "mean", "harmonics")
_HARMONIC_KEYS = ("order", "amplitude", "phase_rad")


def _check_keys(d, known, where):
    if not isinstance(d, dict):
        raise ValueError(f"{where} must be an object (dict)")
    unknown = set(d) - set(known)
    if unknown:
        raise ValueError(f"{where}: unknown key(s) {sorted(unknown)} (known: {', '.join(known)})")


@dataclass
class System:
    """The system as its file states it; `frequency_hz` may be changed per call."""

    coordinates: list
    mass: list
    stiffness: list = field(default_factory=list)
    damping: list = field(default_factory=list)
    clearances: list = field(default_factory=list)
    forcing: dict = field(default_factory=dict)
    initial_state: dict = field(default_factory=dict)

    @classmethod
    def from_dict(cls, d):
        _check_keys(d, _KEYS, "system")
        for e, c in enumerate(d.get("clearances", [])):
            _check_keys(c, _CLEARANCE_KEYS, f"system.clearances[{e}]")
        forcing = d.get("forcing", {})
        _check_keys(forcing, _FORCING_KEYS, "system.forcing")
        for j, h in enumerate(forcing.get("harmonics", [])):
            _check_keys(h, _HARMONIC_KEYS, f"system.forcing.harmonics[{j}]")
        return cls(**copy.deepcopy(d))

    @classmethod
    def from_file(cls, path):
        with open(path, encoding="utf-8") as f:
            return cls.from_dict(json.load(f))

    def to_dict(self):
        d = {"coordinates": list(self.coordinates), "mass": self.mass}
        for key in ("stiffness", "damping"):
            if getattr(self, key):
                d[key] = getattr(self, key)
        d["clearances"] = self.clearances
        d["forcing"] = self.forcing
        if self.initial_state:
            d["initial_state"] = self.initial_state
        return copy.deepcopy(d)

    def with_frequency(self, frequency_hz):
        """A copy forced at another frequency (the CLI's --frequency-hz)."""
        other = copy.deepcopy(self)
        other.forcing["frequency_hz"] = frequency_hz
        return other

    def to_spec(self, solver=None):
        """The v1.SystemSpec; solver: "exact" (default) or "cvode"."""
        spec = pb.SystemSpec(coordinates=self.coordinates)
        for name in ("mass", "stiffness", "damping"):
            rows = getattr(spec, name)
            for row in getattr(self, name) or []:
                rows.add(values=[float(x) for x in row])
        for c in self.clearances:
            element = spec.clearances.add(name=c.get("name", ""),
                                          direction=[float(x) for x in c.get("direction", [])],
                                          stiffness=float(c.get("stiffness", 0.0)),
                                          damping=float(c.get("damping", 0.0)))
            for stop in ("upper", "lower"):
                if c.get(stop) is not None:
                    setattr(element, stop, float(c[stop]))
        forcing = self.forcing or {}
        spec.forcing.frequency_hz = float(forcing.get("frequency_hz", 0.0))
        spec.forcing.mean.extend(float(x) for x in forcing.get("mean", []))
        for h in forcing.get("harmonics", []):
            spec.forcing.harmonics.add(order=int(h.get("order", 0)),
                                       amplitude=[float(x) for x in h.get("amplitude", [])],
                                       phase_rad=[float(x) for x in h.get("phase_rad", [])])
        spec.initial_state.q.extend(float(x) for x in self.initial_state.get("q", []))
        spec.initial_state.v.extend(float(x) for x in self.initial_state.get("v", []))
        if solver is not None:
            kinds = {"exact": pb.SOLVER_KIND_EXACT, "cvode": pb.SOLVER_KIND_CVODE}
            if solver not in kinds:
                raise ValueError(f"solver must be one of {sorted(kinds)}, not {solver!r}")
            spec.solver.kind = kinds[solver]
        return spec


def is_system_parameter_path(name):
    """Whether a system's sweep or branch parameter is a path for the server to parse
    (its system_parameter), not the gear pair's name of the frequency or the excitation
    scale, which keep their enum, as with the CLI."""
    return name not in ("frequency_hz", "excitation_scale")


def system_request_parts(system, inputs, call=None):
    """(SystemSpec, System) of a call given a System or its dict and the call's keyword
    arguments: frequency_hz and the solver's inputs apply, as with the CLI's --system;
    any other model input is about a gear pair and raises ValueError."""
    from gearrattle import model as model_inputs
    if not isinstance(system, System):
        system = System.from_dict(system)
    model = (model_inputs.model_spec(**inputs) if call is None
             else model_inputs.model_spec_for(call, **inputs))
    if model.loading.HasField("frequency_hz"):
        system = system.with_frequency(model.loading.frequency_hz)
    spec = system.to_spec()
    spec.solver.CopyFrom(model.solver)
    model.loading.ClearField("frequency_hz")
    if model.loading.ByteSize() == 0:
        model.ClearField("loading")
    model.ClearField("solver")
    if model.ByteSize() != 0:
        raise ValueError("only frequency_hz and the solver inputs apply to a system; "
                         f"these gear-pair inputs do not: {model}")
    return spec, system


def steady_system_result(response, system):
    """The dict of `steady --system F --json` from a SteadyStateResponse."""
    result = system_orbit_dict(response.system_result)
    result.update({"cache_key": response.cache_key, "cache_hit": response.cache_hit,
                   "system": system.to_dict()})
    return result


def system_simulation_result(header, chunks, summary, outcome):
    """The dict of Client.simulate(system=...) from a Simulate stream's header, chunks
    (SimulateChunk messages) and summary."""
    import numpy as np
    coordinates = list(header.system_coordinates) if header is not None else []
    clearances = list(header.system_clearances) if header is not None else []
    n, e = len(coordinates), len(clearances)

    def column(name, width, dtype):
        values = [v for chunk in chunks for v in getattr(chunk.system_samples, name)]
        return np.asarray(values, dtype=dtype).reshape(-1, width) if width else np.zeros((0, 0))

    events = [{"t": ev.t_s,
               "clearance": clearances[ev.clearance] if 0 <= ev.clearance < e else str(ev.clearance),
               "stop": "upper" if ev.upper else "lower",
               "transition": "enter" if ev.enter else "leave",
               "gap_rate": ev.gap_rate}
              for chunk in chunks for ev in chunk.system_events]
    return {
        "t": np.asarray([t for chunk in chunks for t in chunk.system_samples.t_s]),
        "q": column("q", n, float), "v": column("v", n, float), "a": column("a", n, float),
        "contact": column("contact", e, int),
        "coordinates": coordinates, "clearances": clearances, "events": events,
        "cache_key": header.cache_key if header is not None else "",
        "summary": {"outcome": outcome, "message": summary.message,
                    "t_reached_s": summary.t_reached_s,
                    "final_state": list(summary.final_system_state),
                    "samples": summary.samples, "events": summary.events,
                    "statistics": {"segments": summary.statistics.segments,
                                   "steps": summary.statistics.steps,
                                   "rhs_evaluations": summary.statistics.rhs_evaluations,
                                   "root_returns": summary.statistics.root_returns},
                    "wall_time_s": summary.wall_time_s},
    }


def system_branch_point(point, parameter):
    """A system's BranchPoint as the dict of its `continue --system F --json` line."""
    event = pb.BranchEvent.Name(point.event)[len("BRANCH_EVENT_"):].lower()
    result = {"index": point.index, "value": point.value, "parameter": parameter,
              parameter: point.value, "event": None if event == "none" else event}
    result.update(system_orbit_dict(point.system_orbit))
    if len(point.doubled_branch_system_start) > 0:
        result["doubled_branch_start"] = list(point.doubled_branch_system_start)
        result["doubled_branch_value"] = point.doubled_branch_value
    return result


def system_sweep_point(point, parameter, outer_parameter=None):
    """A system's SweepPoint as the dict of its `sweep --system F --json` line (with the
    outer axis's keys when `outer_parameter` is given)."""
    result = {"index": point.index, "value": point.inner_value, "parameter": parameter,
              parameter: point.inner_value}
    if outer_parameter is not None:
        result.update({"outer_index": point.outer_index, "outer_value": point.outer_value,
                       "outer_parameter": outer_parameter, outer_parameter: point.outer_value})
    result["valid"] = not point.HasField("invalid")
    if point.HasField("invalid"):
        result["violations"] = [{"field": v.field, "description": v.description}
                                for v in point.invalid.violations]
        return result
    result.update(system_orbit_dict(point.system_result))
    result.update({"cache_key": point.cache_key, "cache_hit": point.cache_hit})
    return result


def system_orbit_dict(r):
    """A SystemSteadyResult as the dict of the CLI's keys."""
    outcome = pb.SteadyOutcome.Name(r.outcome)
    return {
        "outcome": outcome[len("STEADY_OUTCOME_"):].lower(),
        "converged": r.converged,
        "message": r.message,
        "periods_to_converge": r.periods_to_converge,
        "multiplicity": r.multiplicity,
        "duration_s": r.duration_s,
        "strobe_state": list(r.strobe_state),
        "strobe_cycle": [list(row.values) for row in r.strobe_cycle],
        "floquet_multipliers": [[mu.re, mu.im] for mu in r.floquet_multipliers],
        "floquet_log_moduli": list(r.floquet_log_moduli),
        "stable": r.stable,
        "grazing": r.grazing,
        "grazing_margin": r.grazing_margin,
        "input_power_w": r.input_power_w,
        "dissipated_power_w": r.dissipated_power_w,
        "coordinates": [{"name": c.name, "max": c.max, "min": c.min, "rms": c.rms,
                         "fourier_amplitudes": list(c.fourier_amplitudes),
                         "velocity_rms": c.velocity_rms}
                        for c in r.coordinates],
        "clearances": [{"name": c.name, "entries_upper": c.entries_upper,
                        "entries_lower": c.entries_lower,
                        "contact_fraction_upper": c.contact_fraction_upper,
                        "contact_fraction_lower": c.contact_fraction_lower,
                        "impact_rate_hz": c.impact_rate_hz,
                        "impact_velocity_rms": c.impact_velocity_rms,
                        "impact_velocity_max": c.impact_velocity_max,
                        "dissipated_power_w": c.dissipated_power_w}
                       for c in r.clearances],
        "statistics": {"segments": r.statistics.segments, "steps": r.statistics.steps,
                       "rhs_evaluations": r.statistics.rhs_evaluations,
                       "root_returns": r.statistics.root_returns},
        "wall_time_s": r.wall_time_s,
    }
