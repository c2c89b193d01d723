"""Writes the seed corpora of tests/fuzz (committed; rerun only to change them).

fuzz_request_validation: byte 0 selects the request type (0 Simulate, 1 SteadyState,
2 Sweep), the rest is the serialized request: valid requests, each RPC's defaults and a
few near-misses, so that fuzzing starts from messages that reach deep into validation.
fuzz_solvers: fixed pseudo-random byte strings (seeded), long enough for every draw.

Run from the repository root with the generated Python stubs on the path:
  PYTHONPATH=build/release/python /usr/bin/python3 tests/fuzz/make_seeds.py
"""

import math
import os
import random

from gearrattle.v1 import gearrattle_pb2 as pb

HERE = os.path.dirname(os.path.abspath(__file__))


def write(directory, name, data):
    path = os.path.join(HERE, "corpus", directory, name)
    with open(path, "wb") as out:
        out.write(data)


def request_seeds():
    seeds = {}
    simulate = pb.SimulateRequest(t_end_s=0.1, sample_dt_s=1e-3, chunk_samples=100)
    simulate.sample_times_s.extend([0.0, 0.0125, 0.05])
    simulate.channels.extend([pb.CHANNEL_X, pb.CHANNEL_A])
    seeds["simulate_valid"] = (0, simulate)
    torques = pb.SimulateRequest(t_end_s=0.05, sample_dt_s=1e-4)
    t = torques.model.loading.torques
    t.driving_mean_nm, t.driving_amplitude_nm, t.load_mean_nm, t.load_amplitude_nm = 10, 5, 10, 5
    torques.model.solver.kind = pb.SOLVER_KIND_CVODE
    torques.model.solver.relative_tolerance = 1e-8
    seeds["simulate_torques_cvode"] = (0, torques)
    seeds["simulate_nan_t_end"] = (0, pb.SimulateRequest(t_end_s=math.nan, sample_dt_s=1e-3))

    steady = pb.SteadyStateRequest(include_orbit=True)
    g = steady.model.gear_pair
    g.pinion_teeth, g.gear_teeth, g.module_mm, g.damping_ratio = 30, 40, 3.0, 0.1
    steady.model.loading.forces.mean_force_n = 400.0
    steady.model.loading.forces.force_amplitude_n = 300.0
    steady.model.loading.frequency_hz = 50.0
    steady.model.damping = pb.DAMPING_LAW_LINEAR
    steady.options.max_periods = 500
    steady.options.samples_per_period = 256
    seeds["steady_valid"] = (1, steady)
    seeds["steady_defaults"] = (1, pb.SteadyStateRequest())
    bad = pb.SteadyStateRequest()
    bad.model.gear_pair.damping_ratio = 1.0
    bad.model.loading.forces.load_ratio = 0.0
    seeds["steady_critical_damping"] = (1, bad)
    # NLvib's two-DOF oscillator with its stop (examples/systems/nlvib_two_dof.json), and
    # the same with a lower stop above the upper one.
    system = pb.SteadyStateRequest()
    s = system.system
    s.coordinates.extend(["q1", "q2"])
    for name, rows in (("mass", [[1, 0], [0, 1]]), ("stiffness", [[1, -1], [-1, 2]]),
                       ("damping", [[0.03, -0.03], [-0.03, 0.06]])):
        for row in rows:
            getattr(s, name).add(values=row)
    s.clearances.add(name="stop", direction=[1, 0], upper=1.0, stiffness=100.0)
    s.forcing.frequency_hz = 0.12
    s.forcing.harmonics.add(order=1, amplitude=[0, 0.1], phase_rad=[0, math.pi / 2])
    seeds["steady_system_valid"] = (1, system)
    crossed = pb.SteadyStateRequest()
    crossed.CopyFrom(system)
    crossed.system.clearances[0].lower = 2.0
    seeds["steady_system_crossed_stops"] = (1, crossed)

    sweep = pb.SweepRequest(continuation=pb.CONTINUATION_FORWARD)
    sweep.inner.parameter = pb.SWEEP_PARAMETER_LOAD_RATIO
    sweep.inner.values.extend([0.3, 0.6, 0.9, 1.2])
    sweep.outer.parameter = pb.SWEEP_PARAMETER_MESH_STIFFNESS_N_PER_M
    sweep.outer.values.extend([5e7, 1e8])
    seeds["sweep_valid_2d"] = (2, sweep)
    teeth = pb.SweepRequest()
    teeth.inner.parameter = pb.SWEEP_PARAMETER_PINION_TEETH
    teeth.inner.values.extend([20, 25.5, -3])
    seeds["sweep_teeth"] = (2, teeth)
    ranged = pb.SweepRequest()
    ranged.inner.parameter = pb.SWEEP_PARAMETER_X0_M
    ranged.inner.range.start, ranged.inner.range.stop, ranged.inner.range.steps = 0.0, 4e-5, 5
    ranged.points.add(begin=1, end=4)
    seeds["sweep_range_selected"] = (2, ranged)
    for name, (kind, message) in seeds.items():
        write("fuzz_request_validation", name, bytes([kind]) + message.SerializeToString())


def solver_seeds():
    generator = random.Random(20261215)
    for i in range(8):
        size = generator.choice([48, 96, 160])
        write("fuzz_solvers", f"random_{i}", bytes(generator.randrange(256) for _ in range(size)))


if __name__ == "__main__":
    request_seeds()
    solver_seeds()
