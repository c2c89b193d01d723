"""A short run of the load tool (load_tool.py) as a test: 8 clients for 20 s against a
real server with a small memory tier, every kind of call in the mix, no unexpected
error, a server RSS that levels off. The 10-minute, 32-client figures are in
docs/operations.md ("Load")."""

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from load_tool import MIX, print_report, run  # noqa: E402

CLIENTS = 8
DURATION_S = float(os.environ.get("GEARRATTLE_LOAD_SECONDS", "20"))
# The memory tier holds 64 results of about 10 kB, and at most CLIENTS calls (plus a
# sweep's borrowed workers) hold buffers at once: once those are warm the RSS must stop
# growing. 16 MB of allowed growth in the second half is far above allocator noise
# (measured: < 1 MB) and is what a leak of 8 kB a call (under one cached result) would
# add over the ~2000 calls of a half.
ALLOWED_GROWTH_MB = 16.0
MAX_RSS_MB = 300.0  # measured peak ~50 MB; anything near this is a runaway


def test_mixed_load_holds_without_errors_and_with_bounded_memory(tmp_path):
    report = run(CLIENTS, DURATION_S, seed=1, workdir=str(tmp_path),
                 server_args=["--cache-entries", "64"])
    print_report(report)
    assert report["unexpected_errors"] == 0, report["first_errors"]
    assert report["server_alive_at_end"]
    assert all(report["kinds"][kind]["calls"] > 0 for kind in MIX)
    rss = report["rss_mb"]
    assert rss["peak"] <= MAX_RSS_MB
    assert rss["peak_second_half"] <= rss["peak_first_half"] + ALLOWED_GROWTH_MB
