"""Results of the CLI's --json output, compared as whole objects.

Everything the CLI prints is compared except what describes one run rather than the
result: whether it came from a cache, the cache key, and the wall time. So a change of
the output's fields (new keys, nested messages) needs no change here, and any field
that differs between two servers fails the comparison. Numbers are compared as the
doubles the JSON text encodes: equal means equal bit for bit.
"""

import json

RUN_KEYS = {"cache_hit", "cache_key", "wall_time_s"}

# The paper's six steady-state cases (scripts/run-main-job.sh): load ratio and damping law.
PAPER_CASES = [(alpha, damping) for damping in ("nonlinear", "linear")
               for alpha in ("0.5", "0.996", "2")]

# The 600-point grid of the scale-out tests.
SWEEP_POINTS = 600
SWEEP = ["sweep", "--param", "load_ratio", "--from", "0.3", "--to", "1.05",
         "--steps", str(SWEEP_POINTS), "--json"]


def without_run_keys(value):
    if isinstance(value, dict):
        return {k: without_run_keys(v) for k, v in value.items() if k not in RUN_KEYS}
    if isinstance(value, list):
        return [without_run_keys(v) for v in value]
    return value


def result(stdout):
    """One JSON object (steady --json): the result, without the run's own keys."""
    return without_run_keys(json.loads(stdout))


def points(stdout):
    """The lines of sweep --json, in the order printed, without the run's own keys."""
    return [without_run_keys(json.loads(line)) for line in stdout.splitlines()]


def cache_hits(stdout):
    """cache_hit of each line (steady: one; sweep: one per point)."""
    return [json.loads(line)["cache_hit"] for line in stdout.splitlines()]


def steady_arguments(alpha, damping):
    return ["steady", "--load-ratio", alpha, "--damping", damping, "--json"]
