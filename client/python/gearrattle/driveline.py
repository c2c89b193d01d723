"""Driveline: a driveline in physical terms (docs/drivelines.md).

    from gearrattle import Client, Driveline
    line = Driveline.from_file("examples/drivelines/neutral_rattle.json")
    with Client() as client:
        d = client.driveline(line)               # the keys of `driveline --json`
        for c in d["driveline"]["contacts"]:
            print(c["name"], c["rattle_index"])
        d = client.driveline(line.with_excitation(speed_rpm=900))

The file and the dict are the DrivelineSpec message of the API, its keys the proto field
names ({"bodies", "couplings", "meshes", "excitation", "solver"}), as `gearrattle
driveline --file` reads it. Every rule about the values is the server's: a bad driveline
raises GearRattleError with code INVALID_ARGUMENT naming the field
("driveline.couplings[0].drive_stages[1].knee_rad").
"""

import copy
import json

from google.protobuf import json_format

from gearrattle._stubs import pb


class Driveline:
    """The driveline as its file states it."""

    def __init__(self, spec):
        self._spec = copy.deepcopy(spec)
        self.to_spec()  # the keys and their types are checked here, the values by the server

    @classmethod
    def from_dict(cls, d):
        return cls(d)

    @classmethod
    def of(cls, driveline):
        """A Driveline from itself, its dict or a file's path."""
        if isinstance(driveline, str):
            return cls.from_file(driveline)
        if isinstance(driveline, dict):
            return cls.from_dict(driveline)
        return driveline

    @classmethod
    def from_file(cls, path):
        with open(path, encoding="utf-8") as f:
            return cls(json.load(f))

    def to_dict(self):
        return copy.deepcopy(self._spec)

    def to_spec(self):
        """The DrivelineSpec message; ValueError names an unknown key or a wrong type."""
        try:
            return json_format.ParseDict(self._spec, pb.DrivelineSpec())
        except json_format.ParseError as e:
            raise ValueError(f"driveline: {e}") from None

    def with_excitation(self, **fields):
        """A copy with these excitation fields replaced (speed_rpm, excitation_scale, ...)."""
        d = self.to_dict()
        d.setdefault("excitation", {}).update(fields)
        return Driveline(d)

    def with_stage(self, coupling, side, index, **fields):
        """A copy with one clutch stage's fields replaced (side "drive" or "coast")."""
        d = self.to_dict()
        for c in d.get("couplings", []):
            if c.get("name") == coupling:
                c[f"{side}_stages"][index].update(fields)
                return Driveline(d)
        raise KeyError(f"no coupling named {coupling!r}")


def _printed(message):
    return json_format.MessageToDict(message, preserving_proto_field_name=True,
                                     including_default_value_fields=True)


def driveline_result(response):
    """The answer as `gearrattle driveline --json` prints it."""
    r = response.system_result
    return {
        "outcome": pb.SteadyOutcome.Name(r.outcome).removeprefix("STEADY_OUTCOME_").lower(),
        "converged": r.converged,
        "multiplicity": r.multiplicity,
        "averaged_periods": r.averaged_periods,
        "stable": r.stable,
        "message": r.message,
        "cache_key": response.cache_key,
        "cache_hit": response.cache_hit,
        "driveline": _printed(response.driveline_result),
        "system_result": _printed(r),
        "resolved_system": _printed(response.resolved_system),
    }


def driveline_sweep_point(point):
    """One point of a driveline's sweep as `driveline --sweep P --json` prints it."""
    out = {"index": point.index, "value": point.inner_value}
    if point.HasField("invalid"):
        out["invalid"] = [{"field": v.field, "description": v.description}
                          for v in point.invalid.violations]
        return out
    r = point.system_result
    out.update({
        "outcome": pb.SteadyOutcome.Name(r.outcome).removeprefix("STEADY_OUTCOME_").lower(),
        "converged": r.converged,
        "multiplicity": r.multiplicity,
        "averaged_periods": r.averaged_periods,
        "stable": r.stable,
        "cache_key": point.cache_key,
        "driveline": _printed(point.driveline_result),
    })
    return out
