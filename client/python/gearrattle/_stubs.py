"""The generated protobuf and gRPC modules, imported in one place.

They are not in the source tree: the CMake target ``python_stubs`` writes them into
``<build>/python/gearrattle`` (found through the package's extended ``__path__``), and
``pip install`` generates them into the installed package (see setup.py).
"""

try:
    from gearrattle.v1 import options_pb2
    from gearrattle.v1 import gearrattle_pb2 as pb
    from gearrattle.v1 import gearrattle_pb2_grpc as pb_grpc
    from gearrattle._rpc.google.rpc import error_details_pb2, status_pb2
    from gearrattle._rpc.grpc.health.v1 import health_pb2
except ImportError as error:  # pragma: no cover - the message is the point
    raise ImportError(
        "the generated gearrattle stubs are missing: build the CMake target python_stubs "
        "and put <build>/python on PYTHONPATH beside client/python, or pip install "
        f"client/python ({error})") from error

__all__ = ["options_pb2", "pb", "pb_grpc", "error_details_pb2", "status_pb2", "health_pb2"]
