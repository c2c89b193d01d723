"""Build hook of the gearrattle package: generate the gRPC stubs into the build.

The stubs are not in the source tree (they are build output). While building, protoc and
grpc_python_plugin (Debian: protobuf-compiler, protobuf-compiler-grpc) turn the protos in
$GEARRATTLE_PROTO_DIR (default: ../../proto from this file) into

    gearrattle/v1/options_pb2.py, gearrattle/v1/gearrattle_pb2.py,
    gearrattle/v1/gearrattle_pb2_grpc.py
    gearrattle/_rpc/google/rpc/{status,error_details}_pb2.py
    gearrattle/_rpc/grpc/health/v1/health_pb2.py

the same layout the CMake target python_stubs writes into <build>/python.
"""

import os
import shutil
import subprocess
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

API_PROTO = "gearrattle/v1/gearrattle.proto"
API_PROTOS = ["gearrattle/v1/options.proto", API_PROTO]
SUPPORT_PROTOS = ["google/rpc/status.proto", "google/rpc/error_details.proto",
                  "grpc/health/v1/health.proto"]


def _tool(name, variable):
    path = os.environ.get(variable) or shutil.which(name)
    if not path:
        raise SystemExit(f"gearrattle: {name} not found (Debian: protobuf-compiler and "
                         f"protobuf-compiler-grpc); or set ${variable}")
    return path


def generate_stubs(proto_dir, out_dir):
    protoc = _tool("protoc", "GEARRATTLE_PROTOC")
    plugin = _tool("grpc_python_plugin", "GEARRATTLE_GRPC_PYTHON_PLUGIN")
    rpc_out = out_dir / "gearrattle" / "_rpc"
    rpc_out.mkdir(parents=True, exist_ok=True)
    base = [protoc, f"--proto_path={proto_dir}"]
    subprocess.run(base + [f"--python_out={out_dir}", f"--grpc_python_out={out_dir}",
                           f"--plugin=protoc-gen-grpc_python={plugin}", *API_PROTOS],
                   check=True, cwd=proto_dir)
    subprocess.run(base + [f"--python_out={rpc_out}", *SUPPORT_PROTOS], check=True,
                   cwd=proto_dir)


class BuildWithStubs(build_py):
    def run(self):
        super().run()
        here = Path(__file__).resolve().parent
        proto_dir = Path(os.environ.get("GEARRATTLE_PROTO_DIR", here.parent.parent / "proto"))
        if not (proto_dir / API_PROTO).is_file():
            raise SystemExit(f"gearrattle: {proto_dir / API_PROTO} not found; build from a "
                             f"checkout or set $GEARRATTLE_PROTO_DIR")
        generate_stubs(proto_dir.resolve(), Path(self.build_lib).resolve())


setup(cmdclass={"build_py": BuildWithStubs})
