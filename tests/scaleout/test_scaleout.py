"""Scale-out end to end: redis-server and three gearrattle-server replicas sharing it, on
127.0.0.1, driven by the real CLI with `sweep --shards 3` over one round_robin target.

The replicas run with --cache-entries 0 (no memory LRU), so that every cache hit they
report was read from Redis, and --workers 1, so that each shard takes long enough for a
replica to be killed in the middle of it.
"""

import json
import os
import subprocess
import sys
import tempfile
import threading
import time
import types

import pytest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "e2e"))
from cluster import RedisProcess, Replica, ipv4_target  # noqa: E402
from conftest import cli  # noqa: E402,F401  (the e2e fixture running the real CLI)
from metrics_scrape import METRICS_LINE, scrape, value  # noqa: E402

POINTS = 600
SWEEP = ["sweep", "--param", "load_ratio", "--from", "0.3", "--to", "1.05",
         "--steps", str(POINTS), "--json"]
REPLICA_FLAGS = ["--cache-entries", "0", "--workers", "1", "--metrics-listen", "127.0.0.1:0"]


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    directory = tmp_path_factory.mktemp("scaleout")
    started = []
    try:
        redis = RedisProcess(str(directory / "redis.log"))
        started.append(redis)
        redis.start()
        replicas = []
        for number in range(3):
            replica = Replica(redis.spec, str(directory / f"replica{number}.log"), REPLICA_FLAGS)
            started.append(replica)
            replica.start()
            replicas.append(replica)
        # The reference: one server on its own, no cache at all.
        single = Replica("none", str(directory / "single.log"))
        started.append(single)
        single.start()
        yield types.SimpleNamespace(redis=redis, replicas=replicas, single=single,
                                    target=ipv4_target(replicas))
    finally:
        for process in reversed(started):
            process.stop()


def sweep_points(stdout):
    """The points of `sweep --json`, in the order printed, without the cache flag."""
    points = [json.loads(line) for line in stdout.splitlines()]
    for point in points:
        point.pop("cache_hit", None)  # invalid points have none
        point.pop("wall_time_s", None)  # of the computation: differs between servers
    return points


def cache_hits(stdout):
    return [json.loads(line)["cache_hit"] for line in stdout.splitlines()]


@pytest.fixture(scope="module")
def reference(cluster, cli):  # noqa: F811
    result = cli(*SWEEP, server=cluster.single.address)
    assert result.returncode == 0, result.stderr
    points = sweep_points(result.stdout)
    assert [point["index"] for point in points] == list(range(POINTS))
    return points


def test_a_sharded_sweep_over_three_replicas_equals_the_sweep_of_one_server(
        cluster, cli, reference):  # noqa: F811
    result = cli("--server", cluster.target, *SWEEP, "--shards", "3")
    assert result.returncode == 0, result.stderr
    assert sweep_points(result.stdout) == reference  # same values, same (index) order
    assert not any(cache_hits(result.stdout)), "Redis was empty: every point is computed"
    # round_robin spread the three calls: every replica served one shard.
    for replica in cluster.replicas:
        assert replica.log_text().count("rpc=Sweep") == 1, replica.log_path
    assert cluster.redis.key_count() == POINTS


def redis_tier_counts(replicas):
    """(hits, misses) of the redis tier summed over the replicas' /metrics."""
    hits = misses = 0.0
    for replica in replicas:
        url = METRICS_LINE.findall(replica.log_text())[-1]
        samples = scrape(url)[0]
        hits += value(samples, "gearrattle_cache_hits_total", tier="redis")
        misses += value(samples, "gearrattle_cache_misses_total", tier="redis")
    return hits, misses


def test_the_same_sweep_again_is_served_entirely_from_redis(cluster, cli, reference):  # noqa: F811
    hits_before, misses_before = redis_tier_counts(cluster.replicas)
    result = cli("--server", cluster.target, *SWEEP, "--shards", "3")
    assert result.returncode == 0, result.stderr
    assert sweep_points(result.stdout) == reference
    assert all(cache_hits(result.stdout))  # no LRU on the replicas: these came from Redis
    hits = sum(replica.log_text().count(f"cache={POINTS // 3}/{POINTS // 3}")
               for replica in cluster.replicas)
    assert hits == 3, "each replica logs its shard as all hits"
    # The replicas' /metrics agree: one redis-tier hit per point, no miss.
    hits_after, misses_after = redis_tier_counts(cluster.replicas)
    assert (hits_after - hits_before, misses_after - misses_before) == (POINTS, 0)


def test_a_replica_killed_mid_sweep_leaves_the_results_identical(cluster, cli, reference):  # noqa: F811
    cluster.redis.flush()  # computed again, so that the shards take a while
    command = [cli.binary, "--server", cluster.target, *SWEEP, "--shards", "3"]
    environment = dict(os.environ)
    environment.pop("GEARRATTLE_SERVER", None)
    with tempfile.TemporaryFile(mode="w+") as stderr:
        process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=stderr, text=True,
                                   env=environment)
        watchdog = threading.Timer(120, process.kill)  # a hung sweep fails, not hangs
        watchdog.start()
        try:
            # Points print in index order, so 20 lines mean shard 0 is 20 points in, and
            # the other shards, started at the same moment, about as far into theirs.
            # The rest is read through the same buffered file: communicate() would read
            # the pipe beside it and lose what readline() had buffered already (seen as
            # a line cut in two by the container tests' copy of this test).
            lines = [process.stdout.readline() for _ in range(20)]
            cluster.replicas[1].kill()
            lines.append(process.stdout.read())
            process.wait()
        finally:
            watchdog.cancel()
            if process.poll() is None:
                process.kill()
                process.wait()
        stderr.seek(0)
        errors = stderr.read()
    assert process.returncode == 0, errors
    stdout = "".join(lines)
    assert sweep_points(stdout) == reference
    assert "a sweep shard failed (UNAVAILABLE" in errors, "the kill must hit a running shard"
    assert not all(cache_hits(stdout)), "Redis was flushed: points were computed again"


def test_a_dns_name_is_a_target_too(cluster, cli):  # noqa: F811
    port = cluster.replicas[0].address.rsplit(":", 1)[1]
    result = cli("describe", server=f"dns:///localhost:{port}")
    assert result.returncode == 0, result.stderr
    assert "redis://" in result.stdout


@pytest.mark.parametrize("axes", [
    # 2-D with continuation: only the outer axis may be split (each line stays whole).
    ["--outer-param", "mean_force_n", "--outer-values", "400,600,800", "--continuation",
     "forward"],
    # 1-D with continuation: one line, so one shard whatever --shards says.
    ["--continuation", "backward"],
    # 2-D without continuation: the longer (inner) axis is split.
    ["--outer-param", "mean_force_n", "--outer-values", "400,800"],
])
def test_sharding_keeps_continuation_lines_whole_and_results_identical(cluster, cli, axes):  # noqa: F811
    grid = ["sweep", "--param", "load_ratio", "--from", "0.9", "--to", "1.02", "--steps", "24",
            "--json", *axes]
    single = cli(*grid, server=cluster.single.address)
    assert single.returncode == 0, single.stderr
    live = [replica for replica in cluster.replicas if replica.running()]
    sharded = cli("--server", ipv4_target(live), *grid, "--shards", "3")
    assert sharded.returncode == 0, sharded.stderr
    assert sweep_points(sharded.stdout) == sweep_points(single.stdout)


def test_losing_redis_degrades_to_computing_and_the_replicas_reconnect(cluster, cli):  # noqa: F811
    replica = next(replica for replica in cluster.replicas if replica.running())
    steady = ["steady", "--json", "--load-ratio", "0.77"]
    cluster.redis.stop()
    down = cli(*steady, server=replica.address)
    assert down.returncode == 0, down.stderr  # computed; no error for the client
    assert json.loads(down.stdout)["cache_hit"] is False
    cluster.redis.start()  # same port, empty
    # The replica retries Redis after its backoff (at most 2 s); until then it computes.
    deadline = time.monotonic() + 20
    while cluster.redis.key_count() == 0 and time.monotonic() < deadline:
        assert cli(*steady, server=replica.address).returncode == 0
        time.sleep(0.2)
    assert cluster.redis.key_count() == 1, "the replica stored its result in Redis again"
    assert "reachable again" in replica.log_text()


def test_a_shard_whose_points_are_all_invalid_reports_them_as_the_unsharded_sweep_does(
        cluster, cli):  # noqa: F811
    # The first half of the grid is invalid (a damping ratio must be >= 0): its shard is
    # streamed point by point with the violations, as the unsharded sweep is.
    grid = ["sweep", "--param", "damping_ratio", "--values", "-0.3,-0.2,-0.1,0.05,0.1,0.2",
            "--json"]
    single = cli(*grid, server=cluster.single.address)
    assert single.returncode == 3, single.stderr  # exit 3: some points were rejected
    expected = sweep_points(single.stdout)
    assert [point["valid"] for point in expected] == [False] * 3 + [True] * 3
    live = [replica for replica in cluster.replicas if replica.running()]
    sharded = cli("--server", ipv4_target(live), *grid, "--shards", "2")
    assert sharded.returncode == 3, sharded.stderr
    assert sweep_points(sharded.stdout) == expected  # the violations of the same points
