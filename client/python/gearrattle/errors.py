"""Failed calls as one Python exception that carries the server's field violations."""

import grpc

from gearrattle._stubs import error_details_pb2, status_pb2

_STATUS_DETAILS_KEY = "grpc-status-details-bin"


class GearRattleError(Exception):
    """A call the server (or the channel) refused.

    code: the grpc.StatusCode; message: the server's text; violations: a list of
    (field, description) pairs from google.rpc.BadRequest, e.g.
    ("model.gear_pair.mesh_stiffness_n_per_m", "-1 is outside the allowed range (0, inf) N/m").
    """

    def __init__(self, code, message, violations=()):
        self.code = code
        self.message = message
        self.violations = list(violations)
        lines = [f"{code.name}: {message}"]
        lines += [f"  {field}: {description}" for field, description in self.violations]
        super().__init__("\n".join(lines))

    @property
    def fields(self):
        """The names of the fields the server rejected, in its order."""
        return [field for field, _ in self.violations]


def violations_from_status_details(serialized):
    """(field, description) pairs of every BadRequest inside a serialized google.rpc.Status."""
    status = status_pb2.Status.FromString(serialized)
    violations = []
    for detail in status.details:
        bad_request = error_details_pb2.BadRequest()
        if detail.Is(bad_request.DESCRIPTOR) and detail.Unpack(bad_request):
            violations += [(v.field, v.description) for v in bad_request.field_violations]
    return violations


def error_from_rpc(rpc_error):
    """The GearRattleError of a grpc.RpcError, details decoded from the trailing metadata."""
    violations = []
    for key, value in rpc_error.trailing_metadata() or ():
        if key == _STATUS_DETAILS_KEY:
            violations += violations_from_status_details(value)
    return GearRattleError(rpc_error.code(), rpc_error.details() or "", violations)


def raise_as_gearrattle_error(call):
    """Runs call(); a grpc.RpcError comes out as GearRattleError (the RpcError chained)."""
    try:
        return call()
    except grpc.RpcError as error:
        raise error_from_rpc(error) from error
