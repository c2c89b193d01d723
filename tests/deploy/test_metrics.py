"""/metrics of a real gearrattle-server, scraped over HTTP after known requests.

Each test starts its own server (127.0.0.1, port 0 for gRPC and for metrics), scrapes
/metrics with urllib before and after driving it through the real CLI, and checks that
exactly the expected series moved by exactly the expected amounts.
"""

import os
import subprocess
import sys
import time
import urllib.parse

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "e2e"))
from metrics_scrape import METRICS_LINE, scrape, value  # noqa: E402,F401
from server_process import ServerProcess, default_binary  # noqa: E402

# Generous: a CI machine shared with builds can stall a process for seconds; these
# bound a wait for a state that, when the code is right, arrives in milliseconds.
_WAIT_S = 30.0


class MetricsServer(ServerProcess):
    """A ServerProcess with --metrics-listen 127.0.0.1:0 and the URL it reported."""

    def __init__(self, directory, extra_args=()):
        super().__init__(default_binary("gearrattle-server"), str(directory / "c.sqlite"),
                         str(directory / "server.log"),
                         ["--metrics-listen", "127.0.0.1:0", *extra_args])
        self.metrics_url = None

    def start(self, timeout_s=30.0):
        address = super().start(timeout_s)
        # The metrics line comes before the gRPC "listening" line, which start() waited
        # for, so it is in the log already. The last one is this run's.
        with open(self.log_path, encoding="utf-8") as log:
            urls = METRICS_LINE.findall(log.read())
        assert urls, f"no 'metrics at' line in {self.log_path}"
        self.metrics_url = urls[-1]
        return address


def requests(samples, method, code):
    return value(samples, "gearrattle_requests_total", method=method, code=code)


def wait_for(url, predicate, what):
    deadline = time.monotonic() + _WAIT_S
    while True:
        samples = scrape(url)[0]
        if predicate(samples):
            return samples
        if time.monotonic() > deadline:
            pytest.fail(f"after {_WAIT_S} s still not {what}")
        time.sleep(0.05)


@pytest.fixture
def server_factory(tmp_path):
    started = []

    def start(*extra_args, directory=tmp_path):
        process = MetricsServer(directory, extra_args)
        process.start()
        started.append(process)
        return process

    yield start
    for process in started:
        process.stop()


def test_metrics_listen_on_loopback_in_the_prometheus_text_format(server_factory):
    server = server_factory()
    assert urllib.parse.urlsplit(server.metrics_url).hostname == "127.0.0.1"
    _, content_type, text = scrape(server.metrics_url)
    assert content_type.startswith("text/plain; version=0.0.4")
    for family, kind in [("gearrattle_requests_total", "counter"),
                         ("gearrattle_request_duration_seconds", "histogram"),
                         ("gearrattle_cache_hits_total", "counter"),
                         ("gearrattle_cache_misses_total", "counter"),
                         ("gearrattle_steady_results_total", "counter"),
                         ("gearrattle_jobs_queued", "gauge"),
                         ("gearrattle_jobs_in_flight", "gauge"),
                         ("gearrattle_samples_streamed_total", "counter")]:
        assert f"# TYPE {family} {kind}\n" in text


def test_a_malformed_address_is_a_usage_error_and_a_taken_port_a_start_failure(
        server_factory, tmp_path):
    command = [default_binary("gearrattle-server"), "--listen", "127.0.0.1:0", "--cache", "none"]
    malformed = subprocess.run(command + ["--metrics-listen", "127.0.0.1:http"],
                               capture_output=True, text=True, timeout=30)
    assert malformed.returncode == 2, malformed.stderr
    assert "--metrics-listen" in malformed.stderr and "[0, 65535]" in malformed.stderr
    taken = urllib.parse.urlsplit(server_factory().metrics_url).netloc  # HOST:PORT in use
    clash = subprocess.run(command + ["--metrics-listen", taken], capture_output=True,
                           text=True, timeout=30)
    assert clash.returncode == 1, clash.stderr
    assert f"cannot listen on {taken}" in clash.stderr


def test_steady_state_calls_count_by_code_latency_and_cache_tier(server_factory, cli):
    server = server_factory()
    before = scrape(server.metrics_url)[0]
    # Computed, then answered by the memory tier. Computing looks the key up twice (the
    # single flight looks again once it owns the flight, cache/single_flight.cc), so the
    # first call misses twice in each tier.
    for _ in range(2):
        result = cli("steady", "--load-ratio", "0.61", server=server.address)
        assert result.returncode == 0, result.stderr
    after = scrape(server.metrics_url)[0]

    def delta(name, **labels):
        return value(after, name, **labels) - value(before, name, **labels)

    assert delta("gearrattle_requests_total", method="SteadyState", code="OK") == 2
    assert delta("gearrattle_cache_misses_total", tier="memory") == 2
    assert delta("gearrattle_cache_hits_total", tier="memory") == 1
    assert delta("gearrattle_cache_misses_total", tier="sqlite") == 2
    assert delta("gearrattle_cache_hits_total", tier="sqlite") == 0
    # Per steady state served, each counted once.
    assert delta("gearrattle_steady_results_total", source="computed") == 1
    assert delta("gearrattle_steady_results_total", source="cache") == 1
    assert delta("gearrattle_steady_results_total", source="shared") == 0
    histogram = "gearrattle_request_duration_seconds"
    assert delta(f"{histogram}_count", method="SteadyState") == 2
    assert delta(f"{histogram}_bucket", method="SteadyState", le="+Inf") == 2
    assert delta(f"{histogram}_sum", method="SteadyState") > 0
    bounds = sorted((float(dict(labels)["le"]), count) for (name, labels), count in after.items()
                    if name == f"{histogram}_bucket" and dict(labels)["method"] == "SteadyState")
    counts = [count for _, count in bounds]
    assert counts == sorted(counts), "histogram buckets must be cumulative"


def test_a_restarted_server_answers_from_the_sqlite_tier(server_factory, cli, tmp_path):
    first = server_factory()
    assert cli("steady", "--load-ratio", "0.62", server=first.address).returncode == 0
    first.stop()
    second = server_factory()  # same directory, so the same SQLite file
    result = cli("steady", "--load-ratio", "0.62", server=second.address)
    assert result.returncode == 0, result.stderr
    samples = scrape(second.metrics_url)[0]
    assert value(samples, "gearrattle_cache_misses_total", tier="memory") == 1
    assert value(samples, "gearrattle_cache_hits_total", tier="sqlite") == 1
    assert value(samples, "gearrattle_cache_misses_total", tier="sqlite") == 0


def test_simulate_counts_every_sample_streamed(server_factory, cli):
    server = server_factory()
    before = scrape(server.metrics_url)[0]
    # t in [0, 0.1] every 1e-4 s, both ends included: 1001 samples.
    result = cli("simulate", "--t-end", "0.1", "--sample-dt", "1e-4", server=server.address)
    assert result.returncode == 0, result.stderr
    assert len(result.stdout.splitlines()) == 1 + 1001  # header + samples
    after = scrape(server.metrics_url)[0]
    assert (value(after, "gearrattle_samples_streamed_total")
            - value(before, "gearrattle_samples_streamed_total")) == 1001
    assert requests(after, "Simulate", "OK") - requests(before, "Simulate", "OK") == 1


def test_refused_and_cheap_calls_are_counted_under_their_codes(server_factory, cli):
    server = server_factory("--max-sweep-points", "4")
    result = cli("sweep", "--param", "load_ratio", "--from", "0.5", "--to", "1", "--steps", "5",
                 server=server.address)
    assert result.returncode == 3, result.stderr  # over this server's limit of 4 points
    assert cli("describe", server=server.address).returncode == 0
    samples = scrape(server.metrics_url)[0]
    assert requests(samples, "Sweep", "RESOURCE_EXHAUSTED") == 1
    assert requests(samples, "Sweep", "OK") == 0
    assert requests(samples, "Describe", "OK") == 1


def test_jobs_in_flight_and_queued_follow_the_worker_pool(server_factory, cli, tmp_path):
    server = server_factory("--workers", "1", "--queue", "4")
    # 10^7 samples that nobody reads: once the pipes and gRPC's flow-control windows
    # fill, the job blocks in its write and holds the only worker for as long as the
    # client lives.
    command = [cli.binary, "--server", server.address, "simulate", "--t-end", "100",
               "--sample-dt", "1e-5"]
    clients = []
    try:
        clients.append(subprocess.Popen(command, stdout=subprocess.PIPE,
                                        stderr=subprocess.DEVNULL))
        wait_for(server.metrics_url,
                 lambda s: value(s, "gearrattle_jobs_in_flight") == 1, "one job in flight")
        clients.append(subprocess.Popen(command, stdout=subprocess.PIPE,
                                        stderr=subprocess.DEVNULL))
        samples = wait_for(server.metrics_url,
                           lambda s: value(s, "gearrattle_jobs_queued") == 1, "one job queued")
        assert value(samples, "gearrattle_jobs_in_flight") == 1  # one worker, still busy
    finally:
        for client in clients:
            client.kill()
            client.wait()
    # Both calls are cancelled when their clients vanish; the queued one still runs (and
    # finishes at once) before the pool is idle again.
    samples = wait_for(server.metrics_url,
                       lambda s: value(s, "gearrattle_jobs_in_flight") == 0
                       and value(s, "gearrattle_jobs_queued") == 0
                       and requests(s, "Simulate", "CANCELLED") == 2,
                       "idle with both simulations counted as CANCELLED")
    assert value(samples, "gearrattle_samples_streamed_total") > 0
