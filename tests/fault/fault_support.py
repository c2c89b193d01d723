"""What the fault, access and load tests share: the generated stubs, real server
processes (tests/e2e/server_process.py, extended with SIGKILL and the pid), request
builders and a comparison that ignores whether an answer came from the cache.

PYTHONPATH must hold <build>/python (CTest sets it); outside CTest the release build's
stubs are used.
"""

import os
import signal
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "e2e"))
if not any(os.path.isdir(os.path.join(p, "gearrattle", "v1")) for p in sys.path if p):
    sys.path.insert(0, os.path.join(ROOT, "build", "release", "python"))

import grpc  # noqa: E402
from gearrattle.v1 import gearrattle_pb2 as pb  # noqa: E402,F401
from gearrattle.v1 import gearrattle_pb2_grpc as pb_grpc  # noqa: E402
from server_process import ServerProcess, default_binary  # noqa: E402,F401


class KillableServer(ServerProcess):
    """A ServerProcess that can also die abruptly and be watched by pid (setpriv execs
    the server, so the pid is the server's)."""

    @property
    def pid(self):
        return self._process.pid

    @property
    def process(self):
        return self._process

    def kill9(self):
        """SIGKILL: no drain, no cleanup, no flush; returns once the process is reaped."""
        process, self._process = self._process, None
        process.send_signal(signal.SIGKILL)
        process.wait()
        if self._drain is not None:
            self._drain.join(timeout=5)

    def log_text(self):
        with open(self.log_path, encoding="utf-8", errors="replace") as log:
            return log.read()


def server_binary():
    binary = default_binary("gearrattle-server")
    if not os.access(binary, os.X_OK):
        raise RuntimeError(f"gearrattle-server not found at {binary}; build it or set "
                           f"GEARRATTLE_SERVER_BIN")
    return binary


def stub(address, credentials=None, options=()):
    channel = (grpc.secure_channel(address, credentials, options=options) if credentials
               else grpc.insecure_channel(address, options=options))
    return channel, pb_grpc.GearRattleStub(channel)


def model(load_ratio, damping=pb.DAMPING_LAW_NONLINEAR):
    spec = pb.ModelSpec()
    spec.loading.forces.load_ratio = load_ratio
    spec.damping = damping
    return spec


def steady_request(load_ratio, samples_per_period=256, include_orbit=False):
    request = pb.SteadyStateRequest(model=model(load_ratio), include_orbit=include_orbit)
    request.options.samples_per_period = samples_per_period
    return request


def sweep_request(values, samples_per_period=256, parameter="load_ratio"):
    request = pb.SweepRequest(model=model(1.0))
    request.inner.parameter = pb.SweepParameter.Value("SWEEP_PARAMETER_" + parameter.upper())
    request.inner.values.extend(values)
    request.options.samples_per_period = samples_per_period
    return request


def without_cache_flags(message):
    """A copy without the fields that say where and how fast an answer was made (a
    cached answer carries the wall time of the computation that stored it)."""
    copy = type(message)()
    copy.CopyFrom(message)
    copy.ClearField("cache_hit")
    if copy.HasField("result"):
        copy.result.ClearField("wall_time_s")
    if hasattr(copy, "completed"):
        copy.ClearField("completed")  # the order points finish in depends on the threads
    return copy
