#!/usr/bin/python3
"""Independent peer of GearRattle's exact system engine, on scipy.integrate.solve_ivp.

The same model (docs/systems.md: M q'' + C q' + K q + sum_e w_e f_e = f(t)) read from a
system file, different numerics: each region's ODE integrated by DOP853 at rtol 1e-12,
every stop crossing a terminal event on its gap, the region switched there and the
integration restarted; the steady state by the stroboscopic map from rest, converged
when the strobe states repeat with period k <= 4 within 2e-9 of the length scale (as the
gear-pair peer's 1e-13 m of b = 50 um). Meant for side-by-side timing
(docs/performance.md), not for production use.

    /usr/bin/python3 bench/peers/scipy_system_peer.py examples/systems/idler_train.json \\
        --frequency-hz 2400 [--repetitions 3] [--json]
"""

import argparse
import json
import math
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

RTOL = 1e-12
RELATIVE_ATOL = 2e-11     # of the length scale on q (the gear peer's 1e-15 m of 50 um)
RELATIVE_STROBE = 2e-9    # of the length scale
MAX_PERIODS = 5000
MAX_MULTIPLICITY = 4


class System:
    def __init__(self, spec, frequency_hz=None):
        self.names = spec["coordinates"]
        n = self.n = len(self.names)
        self.M = np.array(spec["mass"], dtype=float)
        self.K = np.array(spec.get("stiffness") or np.zeros((n, n)), dtype=float)
        self.C = np.array(spec.get("damping") or np.zeros((n, n)), dtype=float)
        self.Minv = np.linalg.inv(self.M)
        self.elements = []
        for c in spec.get("clearances", []):
            self.elements.append((np.array(c["direction"], dtype=float), c.get("upper"),
                                  c.get("lower"), float(c["stiffness"]), float(c.get("damping", 0))))
        forcing = spec["forcing"]
        self.f = frequency_hz or forcing["frequency_hz"]
        self.w = 2 * math.pi * self.f
        self.T = 1.0 / self.f
        self.mean = np.array(forcing.get("mean") or np.zeros(n), dtype=float)
        self.harmonics = [(h["order"], np.array(h["amplitude"], dtype=float),
                           np.array(h.get("phase_rad") or np.zeros(n), dtype=float))
                          for h in forcing.get("harmonics", [])]
        scale = 0.0
        for _, u, l, _, _ in self.elements:
            for stop in (u, l):
                if stop is not None:
                    scale = max(scale, abs(stop))
            if u is not None and l is not None:
                scale = max(scale, u - l)
        self.length = scale if scale > 0 else 1.0
        k_all = self.K + sum(k * np.outer(d, d) for d, _, _, k, _ in self.elements)
        largest = max(np.linalg.eigvals(self.Minv @ k_all).real)
        self.rate = math.sqrt(largest) if largest > 0 else self.w

    def force(self, t):
        f = self.mean.copy()
        for order, a, phi in self.harmonics:
            f += a * np.sin(order * self.w * t + phi)
        return f

    def rhs(self, t, y, states):
        n = self.n
        q, v = y[:n], y[n:]
        total = self.force(t) - self.C @ v - self.K @ q
        for (d, u, l, k, c), s in zip(self.elements, states):
            if s == 0:
                continue
            g, gdot = d @ q, d @ v
            stop = u if s > 0 else l
            total -= d * (k * (g - stop) + c * gdot)
        return np.concatenate([v, self.Minv @ total])

    def state_of(self, q, v, states=None):
        """Each element's region at (q, v): beyond a stop is contact; on it, the way it moves."""
        out = []
        for e, (d, u, l, _, _) in enumerate(self.elements):
            g, gdot = d @ q, d @ v
            if u is not None and (g > u or (g == u and gdot > 0)):
                out.append(1)
            elif l is not None and (g < l or (g == l and gdot < 0)):
                out.append(-1)
            else:
                out.append(0)
        return out

    def events(self, states, on_boundary):
        """Terminal events: each stop an element can reach from its state, the direction
        it must cross in; the stop a segment starts on (on_boundary: element, side) gets
        the turning point of its gap instead, since one DOP853 step can go inward and
        come back (g = 0 at the start reads as a crossing), and the gap cannot return to
        the stop before it turns."""
        functions = []
        n = self.n
        for e, ((d, u, l, _, _), s) in enumerate(zip(self.elements, states)):
            for stop, side in ((u, 1), (l, -1)):
                if stop is None or (s != 0 and s != side):
                    continue
                if on_boundary == (e, side):
                    def turning(t, y, d=d):
                        return d @ y[n:]
                    turning.terminal = True
                    turning.direction = 0
                    turning.element, turning.side = e, None
                    functions.append(turning)
                    continue
                def crossing(t, y, d=d, stop=stop):
                    return d @ y[:n] - stop
                crossing.terminal = True
                # From free flight the gap crosses outward, from contact back inward.
                crossing.direction = float(side if s == 0 else -side)
                crossing.element, crossing.side = e, side
                functions.append(crossing)
        return functions

    def period(self, t0, y0, states):
        """One forcing period from t0: the state at t0 + T, the element states, segments."""
        t, y, segments = t0, y0, 0
        t_end = t0 + self.T
        atol = np.concatenate([np.full(self.n, RELATIVE_ATOL * self.length),
                               np.full(self.n, RELATIVE_ATOL * self.length * self.rate)])
        on_boundary = None
        while t < t_end:
            events = self.events(states, on_boundary)
            sol = solve_ivp(lambda tt, yy: self.rhs(tt, yy, states), (t, t_end), y,
                            method="DOP853", rtol=RTOL, atol=atol, events=events)
            segments += 1
            if sol.status < 0:
                raise RuntimeError("solve_ivp failed: " + sol.message)
            if sol.status == 0:
                return sol.y[:, -1], states, segments
            # The earliest terminal event ended the segment.
            first = min((te[0], i) for i, te in enumerate(sol.t_events) if len(te))
            i = first[1]
            t, y = sol.t_events[i][0], sol.y_events[i][0]
            f = events[i]
            on_boundary = None
            if f.side is not None:
                states = list(states)
                states[f.element] = f.side if states[f.element] == 0 else 0
                on_boundary = (f.element, f.side)
        return y, states, segments


def steady_state(system):
    n = system.n
    y = np.zeros(2 * n)
    states = system.state_of(y[:n], y[n:])
    history = [y]
    tol = RELATIVE_STROBE * system.length
    segments = 0
    for p in range(1, MAX_PERIODS + 1):
        y, states, s = system.period((p - 1) * system.T, y, states)
        segments += s
        history.append(y)
        for k in range(1, MAX_MULTIPLICITY + 1):
            if len(history) <= 2 * k:
                break
            if all(np.all(np.abs(history[-1 - j][:n] - history[-1 - j - k][:n]) < tol) and
                   np.all(np.abs(history[-1 - j][n:] - history[-1 - j - k][n:]) < tol * system.rate)
                   for j in range(k)):
                return {"converged": True, "periods": p, "multiplicity": k,
                        "strobe_state": list(map(float, y)), "segments": segments}
    return {"converged": False, "periods": MAX_PERIODS, "segments": segments,
            "strobe_state": list(map(float, y))}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("system")
    parser.add_argument("--frequency-hz", type=float)
    parser.add_argument("--repetitions", type=int, default=1)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with open(args.system, encoding="utf-8") as f:
        system = System(json.load(f), args.frequency_hz)
    times, result = [], None
    for _ in range(args.repetitions):
        started = time.perf_counter()
        result = steady_state(system)
        times.append(time.perf_counter() - started)
    result["median_s"] = statistics.median(times)
    result["times_s"] = times
    print(json.dumps(result) if args.json else json.dumps(result, indent=1))
    return 0 if result["converged"] else 1


if __name__ == "__main__":
    sys.exit(main())
