#!/usr/bin/python3
"""Independent peer of gearrattle-paper-cases, built on scipy.integrate.solve_ivp.

Same model (docs/model.md), different numerics: instead of GearRattle's piecewise closed
forms, each region's ODE is integrated numerically with DOP853, and region switches are
terminal events at x = +-b.  Meant for side-by-side comparison (bench/peers/run_peers.py),
not for production use.

Run with Debian's interpreter, which has scipy and numpy:
    /usr/bin/python3 bench/peers/scipy_peer.py [--case nonlinear:0.5] [--json]
"""

import argparse
import json
import math
import statistics
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

DRIVEN, FREE, DRIVING = -1, 0, 1  # regions: x <= -b, |x| < b, x >= b

RTOL = 1e-12
X_ATOL = 1e-15            # m; the v tolerance is X_ATOL * w_n
STROBE_TOL = 1e-13        # m; the v tolerance is STROBE_TOL * w_n
MAX_PERIODS = 200
SAMPLES_PER_SEGMENT = 48  # dense-output samples per segment in the metrics period
GRID_SAMPLES = 2048       # x on t_j = j T / GRID_SAMPLES over the metrics period (JSON)
MAX_SEGMENTS_PER_PERIOD = 200000

# Crossings missed by the step sign test and recovered at the next turning point
# (reset per case, reported in the JSON).
STATS = {"late_crossings": 0}


class Params:
    """The model at GearRattle's defaults (MODEL.md, Table 1 + our choices)."""

    def __init__(self, alpha, law, module=2e-3, z_p=25, z_g=46, i_p=1.39e-4, i_g=1.63e-4,
                 pressure_angle_deg=20.0, b=50e-6, k=1e8, zeta=0.05, f_m=600.0, hz=20.0):
        if law not in ("nonlinear", "linear"):
            raise ValueError("damping law must be 'nonlinear' or 'linear'")
        cos_pa = math.cos(math.radians(pressure_angle_deg))
        r_p = module * z_p * cos_pa / 2.0
        r_g = module * z_g * cos_pa / 2.0
        self.law = law
        self.alpha = alpha
        self.m = i_p * i_g / (i_g * r_p ** 2 + i_p * r_g ** 2)
        self.k = k
        self.b = b
        self.c = 2.0 * zeta * math.sqrt(k * self.m)
        self.wn = math.sqrt(k / self.m)
        self.fm = math.copysign(f_m, alpha)  # alpha < 0: the load on the coast side
        self.fp = abs(f_m / alpha)
        self.w = 2.0 * math.pi * hz
        self.T = 2.0 * math.pi / self.w

    def damping(self, region):
        if self.law == "linear" or region != FREE:
            return self.c
        return 0.0

    def force(self, t):
        return self.fm + self.fp * math.sin(self.w * t)

    def accel(self, t, x, v, region):
        """x'' in a given region (the region decides f_k and f_c, not x itself)."""
        if region == DRIVING:
            spring = self.k * (x - self.b)
        elif region == DRIVEN:
            spring = self.k * (x + self.b)
        else:
            spring = 0.0
        return (self.force(t) - self.damping(region) * v - spring) / self.m

    def accel_vec(self, t, x, v, region):
        if region == DRIVING:
            spring = self.k * (x - self.b)
        elif region == DRIVEN:
            spring = self.k * (x + self.b)
        else:
            spring = 0.0 * x
        f = self.fm + self.fp * np.sin(self.w * t)
        return (f - self.damping(region) * v - spring) / self.m


class Metrics:
    """Accumulates the orbit metrics over the metrics period."""

    def __init__(self):
        self.x_max = -math.inf
        self.x_min = math.inf
        self.a_max = -math.inf
        self.a_min = math.inf
        self.entries = {DRIVING: 0, DRIVEN: 0}
        self.time_in = {DRIVING: 0.0, FREE: 0.0, DRIVEN: 0.0}
        self.grid_x = []  # x at t_j = j T / GRID_SAMPLES, in order

    def point_x(self, x):
        self.x_max = max(self.x_max, x)
        self.x_min = min(self.x_min, x)

    def point_a(self, a):
        self.a_max = max(self.a_max, a)
        self.a_min = min(self.a_min, a)

    def status(self):
        touched_driving = self.time_in[DRIVING] > 0.0 or self.entries[DRIVING] > 0
        touched_driven = self.time_in[DRIVEN] > 0.0 or self.entries[DRIVEN] > 0
        left_contact = self.time_in[FREE] > 0.0 or sum(self.entries.values()) > 0
        if touched_driving and touched_driven:
            return "double_sided"
        if not touched_driving and not touched_driven:
            return "no_contact"
        if not left_contact:
            return "non_impact"
        return "single_sided_driving" if touched_driving else "single_sided_driven"


def segment_metrics(p, sol, t0, t1, region, metrics):
    """Sample x and x'' on one segment; refine the sampled extremes of x''."""
    metrics.time_in[region] += t1 - t0
    if t1 <= t0:
        return
    # Grid points in [t0, t1) (the last segment ends at T, which is t_0 of the next period).
    j0 = math.ceil(t0 / p.T * GRID_SAMPLES)
    j1 = math.ceil(t1 / p.T * GRID_SAMPLES)
    for j in range(max(j0, len(metrics.grid_x)), min(j1, GRID_SAMPLES)):
        metrics.grid_x.append(float(sol(j * p.T / GRID_SAMPLES)[0]))
    ts = np.linspace(t0, t1, SAMPLES_PER_SEGMENT + 1)
    ys = sol(ts)
    xs, vs = ys[0], ys[1]
    a_s = p.accel_vec(ts, xs, vs, region)
    metrics.point_x(float(xs.max()))
    metrics.point_x(float(xs.min()))
    h = (t1 - t0) / SAMPLES_PER_SEGMENT

    def a_at(t):
        y = sol(t)
        return p.accel(t, y[0], y[1], region)

    for idx, sign in ((int(a_s.argmax()), 1.0), (int(a_s.argmin()), -1.0)):
        lo = max(t0, ts[idx] - h)
        hi = min(t1, ts[idx] + h)
        best = a_s[idx]
        if 0 < idx < SAMPLES_PER_SEGMENT:  # interior extreme of the samples: refine
            res = minimize_scalar(lambda t: -sign * a_at(t), bounds=(lo, hi),
                                  method="bounded", options={"xatol": 1e-12 * p.T})
            if res.success:
                best = sign * max(sign * best, -res.fun)
        metrics.point_a(float(best))


def run_period(p, state, region, next_v_dir, metrics=None):
    """Integrates one forcing period, t in [0, T], from state at t = 0.

    Segments end at x = +-b (region switch, the new region chosen by the sign of v) and at
    v = 0 (so that x is monotone on every segment: a crossing that the sign test of a
    step missed, a grazing dip across a boundary, is found at the next turning point and
    located by brentq on the dense output).  next_v_dir is the direction of the next zero
    of v (+1: v goes - to +), alternated so a segment starting at v = 0 does not stop at
    once.  Returns (state, region, next_v_dir, segments)."""
    b = p.b
    t = 0.0
    x, v = state
    segments = 0
    atol = [X_ATOL, X_ATOL * p.wn]
    on_boundary = None  # the boundary the current segment starts on, if any

    while t < p.T:
        segments += 1
        if segments > MAX_SEGMENTS_PER_PERIOD:
            raise RuntimeError("too many segments in one period")
        reg = region

        def rhs(tt, y):
            return [y[1], p.accel(tt, y[0], y[1], reg)]

        events = []
        kinds = []
        # The boundary the segment starts on gets no event: the direction alone does not
        # keep it from being re-detected, since one DOP853 step can go inward and come
        # back (g = 0 at the start, g > 0 at the step end reads as an upward crossing).
        # x cannot return to it before the next zero of v, where the segment ends anyway.
        if (reg == DRIVING or reg == FREE) and on_boundary != "b+":
            def ev_up(tt, y):
                return y[0] - b
            ev_up.terminal = True
            ev_up.direction = -1.0 if reg == DRIVING else 1.0
            events.append(ev_up)
            kinds.append("b+")
        if (reg == DRIVEN or reg == FREE) and on_boundary != "b-":
            def ev_dn(tt, y):
                return y[0] + b
            ev_dn.terminal = True
            ev_dn.direction = 1.0 if reg == DRIVEN else -1.0
            events.append(ev_dn)
            kinds.append("b-")

        def ev_v(tt, y):
            return y[1]
        ev_v.terminal = True
        ev_v.direction = float(next_v_dir)
        events.append(ev_v)
        kinds.append("v0")

        sol = solve_ivp(rhs, (t, p.T), [x, v], method="DOP853", rtol=RTOL, atol=atol,
                        events=events, dense_output=True)
        if sol.status < 0:
            raise RuntimeError("solve_ivp failed: " + sol.message)

        # Which event ended the segment (the earliest terminal one), if any.
        hit = None
        for i, te in enumerate(sol.t_events):
            if len(te) and (hit is None or te[0] < hit[1]):
                hit = (i, te[0], sol.y_events[i][0])
        if hit is None:  # reached t = T
            t_end, y_end = p.T, sol.y[:, -1]
            kind = "T"
        else:
            t_end, y_end, kind = hit[1], hit[2], kinds[hit[0]]

        # A turning point beyond a boundary of the region means a crossing was missed.
        if kind == "v0":
            xb = y_end[0]
            missed = None
            if reg == DRIVING and xb < b:
                missed = ("b+", b)
            elif reg == DRIVEN and xb > -b:
                missed = ("b-", -b)
            elif reg == FREE and xb > b:
                missed = ("b+", b)
            elif reg == FREE and xb < -b:
                missed = ("b-", -b)
            if missed is not None:
                STATS["late_crossings"] += 1
                level = missed[1]
                t_root = brentq(lambda tt: sol.sol(tt)[0] - level, t, t_end,
                                xtol=1e-16 * p.T, rtol=4 * np.finfo(float).eps)
                t_end, y_end, kind = t_root, sol.sol(t_root), missed[0]

        if metrics is not None:
            segment_metrics(p, sol.sol, t, t_end, reg, metrics)
            metrics.point_x(float(y_end[0]))
            metrics.point_a(p.accel(t_end, y_end[0], y_end[1], reg))

        x, v = float(y_end[0]), float(y_end[1])
        t = t_end
        if kind == "T":
            break
        on_boundary = None
        if kind == "v0":
            next_v_dir = -next_v_dir
            continue
        # Boundary switch: snap x onto the boundary, choose the region by v.
        if kind == "b+":
            x = b
            new_region = DRIVING if v > 0 else FREE
        else:
            x = -b
            new_region = DRIVEN if v < 0 else FREE
        if new_region == reg:  # v == 0 exactly on the boundary: not handled
            raise RuntimeError("stationary state on a boundary at t=%g" % t)
        if metrics is not None:
            metrics.point_a(p.accel(t, x, v, new_region))  # the other one-sided limit
            if new_region != FREE:
                metrics.entries[new_region] += 1
        region = new_region
        on_boundary = kind
        next_v_dir = 1 if v < 0 else -1
    return (x, v), region, next_v_dir, segments


def initial_region(p, x):
    if x >= p.b:
        return DRIVING
    if x <= -p.b:
        return DRIVEN
    return FREE


def steady_state(p, x0=0.0, v0=0.0):
    t_start = time.perf_counter()
    state = (x0, v0)
    region = initial_region(p, x0)
    if v0 != 0.0:
        next_v_dir = 1 if v0 < 0 else -1
    else:
        next_v_dir = -1 if p.accel(0.0, x0, v0, region) > 0 else 1
    total_segments = 0
    STATS["late_crossings"] = 0
    periods = 0
    converged = False
    while periods < MAX_PERIODS:
        prev = state
        state, region, next_v_dir, segs = run_period(p, state, region, next_v_dir)
        total_segments += segs
        periods += 1
        if periods >= 2 and abs(state[0] - prev[0]) < STROBE_TOL and \
                abs(state[1] - prev[1]) < STROBE_TOL * p.wn:
            converged = True
            break
    metrics = Metrics()
    # One more period from the converged strobe point; the region at t = 0 counts too.
    end_state, _, _, segs = run_period(p, state, region, next_v_dir, metrics)
    total_segments += segs
    return {
        "damping": p.law,
        "alpha": p.alpha,
        "status": metrics.status() if converged else "not_converged",
        "periods": periods,
        "k": 1,
        "x_max_m": metrics.x_max,
        "x_min_m": metrics.x_min,
        "a_max_m_s2": metrics.a_max,
        "a_min_m_s2": metrics.a_min,
        "entries_driving": metrics.entries[DRIVING],
        "entries_driven": metrics.entries[DRIVEN],
        "strobe_x_m": state[0],
        "strobe_v_m_s": state[1],
        "closure_x_m": abs(end_state[0] - state[0]),
        "segments": total_segments,
        "late_crossings": STATS["late_crossings"],
        "seconds": time.perf_counter() - t_start,
        "grid_x_m": metrics.grid_x,
    }


HEADER = "%-9s %6s %-21s %7s %5s %13s %13s %12s %12s %5s %5s" % (
    "damping", "alpha", "status", "periods", "k", "x_max_m", "x_min_m", "a_max_m_s2",
    "a_min_m_s2", "in+", "in-")


def table_row(r):
    return "%-9s %6.3f %-21s %7d %5d %13.6e %13.6e %12.5e %12.5e %5d %5d" % (
        r["damping"], r["alpha"], r["status"], r["periods"], r["k"], r["x_max_m"],
        r["x_min_m"], r["a_max_m_s2"], r["a_min_m_s2"], r["entries_driving"],
        r["entries_driven"])


def parse_case(text):
    try:
        law, alpha = text.split(":")
        alpha = float(alpha)
    except ValueError:
        raise argparse.ArgumentTypeError("expected LAW:ALPHA, e.g. nonlinear:0.5")
    if law not in ("nonlinear", "linear"):
        raise argparse.ArgumentTypeError("LAW must be nonlinear or linear, got %r" % law)
    if not math.isfinite(alpha) or alpha == 0.0:
        raise argparse.ArgumentTypeError("ALPHA must be finite and non-zero")
    return law, alpha


def main(argv):
    global X_ATOL
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", type=parse_case, action="append",
                    help="LAW:ALPHA, e.g. nonlinear:0.5 (repeatable; default: the six "
                         "paper cases)")
    ap.add_argument("--json", action="store_true", help="print JSON instead of the table")
    ap.add_argument("--json-out", metavar="PATH",
                    help="also write the JSON to PATH (the table still goes to stdout)")
    ap.add_argument("--x-atol", type=float, default=X_ATOL, metavar="M",
                    help="absolute tolerance on x in m (default %(default)g; v gets "
                         "x_atol * w_n)")
    ap.add_argument("--repetitions", type=int, default=1, metavar="R",
                    help="solve each case R times; 'seconds' is the median (default 1)")
    args = ap.parse_args(argv)
    if args.repetitions < 1:
        ap.error("--repetitions must be at least 1")
    X_ATOL = args.x_atol
    cases = args.case or [(law, a) for law in ("nonlinear", "linear")
                          for a in (0.5, 0.996, 2.0)]
    results = []
    if not args.json:
        print(HEADER, flush=True)
    for law, alpha in cases:
        runs = [steady_state(Params(alpha, law)) for _ in range(args.repetitions)]
        r = runs[0]
        r["seconds_each"] = [run["seconds"] for run in runs]
        r["seconds"] = statistics.median(r["seconds_each"])
        results.append(r)
        if not args.json:
            print(table_row(r), flush=True)
    doc = {"solver": "scipy.integrate.solve_ivp DOP853", "rtol": RTOL, "x_atol_m": X_ATOL,
           "strobe_tol_m": STROBE_TOL, "cases": results}
    if args.json:
        json.dump(doc, sys.stdout, indent=1)
        print()
    if args.json_out:
        with open(args.json_out, "w") as f:
            json.dump(doc, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
