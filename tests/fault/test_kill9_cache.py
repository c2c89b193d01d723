"""SIGKILL of a real server at random moments while it fills its SQLite cache, again and
again: the file must stay sound and every entry it serves afterwards must equal a fresh
computation.

Each round starts the server on the same file and sends a sweep of points drawn from a
fixed pool (so that later rounds both read entries and write new ones); after a random
number of streamed points, plus a random sub-millisecond to millisecond delay, the
process is killed with SIGKILL. The server stores each point in the cache as it
finishes it, so the kill lands among writes. The random generator has a fixed seed, so
a failure replays the same schedule. GEARRATTLE_FAULT_KILLS sets the number of kills
(default 100, the issue's minimum).
"""

import os
import random
import sqlite3
import time


from fault_support import (KillableServer, server_binary, steady_request, stub, sweep_request,
                           without_cache_flags)

KILLS = int(os.environ.get("GEARRATTLE_FAULT_KILLS", "100"))
POINTS_PER_ROUND = 24
# A pool of distinct load ratios: 600 keys at most, so the final fresh recomputation of
# every key stays within a few seconds, while 100 rounds of 24 draws both revisit
# entries (reads) and add new ones (writes) until late in the run.
POOL = [round(0.3 + 0.0015 * k, 6) for k in range(600)]


def integrity(path):
    connection = sqlite3.connect(path)
    try:
        rows = connection.execute("PRAGMA integrity_check").fetchall()
        count = connection.execute("SELECT COUNT(*) FROM entries").fetchone()[0]
    finally:
        connection.close()
    return [row[0] for row in rows], count


def sweep_points(address, values):
    channel, gearrattle = stub(address)
    with channel:
        points = list(gearrattle.Sweep(sweep_request(values), timeout=120))
    return {point.index: point for point in points}


def steady_states(address, values):
    """SteadyState with the orbit for each value: the whole cached value (sweep points
    leave the orbit out)."""
    channel, gearrattle = stub(address)
    with channel:
        return [gearrattle.SteadyState(steady_request(value, include_orbit=True), timeout=60)
                for value in values]


def test_sigkill_while_writing_the_cache_never_corrupts_or_serves_a_wrong_entry(tmp_path):
    rng = random.Random(20261215)
    cache = str(tmp_path / "steady.sqlite")
    server = KillableServer(server_binary(), cache, str(tmp_path / "server.log"),
                            extra_args=["--workers", "2", "--log-level", "warn"])
    requested = set()
    mid_stream_kills = 0
    rows_seen = []
    for round_number in range(KILLS):
        values = rng.sample(POOL, POINTS_PER_ROUND)
        requested.update(values)
        kill_after = rng.randint(1, POINTS_PER_ROUND - 2)
        delay_s = rng.uniform(0.0, 0.004)  # up to about one point's computation
        server.start()
        channel, gearrattle = stub(server.address)
        received = 0
        stream = gearrattle.Sweep(sweep_request(values), timeout=60)
        try:
            for _ in stream:
                received += 1
                if received == kill_after:
                    break
        finally:
            time.sleep(delay_s)
            server.kill9()
            channel.close()
        if received < POINTS_PER_ROUND:
            mid_stream_kills += 1
        if round_number % 25 == 0:  # a sound file along the way, not only at the end
            checks, count = integrity(cache)
            assert checks == ["ok"], f"after {round_number + 1} kills: {checks}"
            rows_seen.append(count)

    checks, rows = integrity(cache)
    assert checks == ["ok"]
    assert mid_stream_kills == KILLS, "every kill must interrupt a sweep that is writing"
    # The kills landed while the cache was still growing (rows never vanish either).
    growth = rows_seen + [rows]
    assert growth == sorted(growth) and rows > growth[0] > 0, growth

    # What the survivor serves, against a server that computes everything afresh.
    values = sorted(requested)
    server.start()
    try:
        served = sweep_points(server.address, values)
        served_steady = steady_states(server.address, values)
    finally:
        server.stop()
    fresh_server = KillableServer(server_binary(), str(tmp_path / "fresh.sqlite"),
                                  str(tmp_path / "fresh.log"), extra_args=["--workers", "2"])
    with fresh_server:
        fresh = sweep_points(fresh_server.address, values)
    fresh_steady_server = KillableServer(server_binary(), str(tmp_path / "fresh-steady.sqlite"),
                                         str(tmp_path / "fresh-steady.log"))
    with fresh_steady_server:
        fresh_steady = steady_states(fresh_steady_server.address, values)

    assert len(served) == len(fresh) == len(values)
    hits = sum(point.cache_hit for point in served.values())
    assert not any(point.cache_hit for point in fresh.values())
    mismatches = [index for index in fresh
                  if without_cache_flags(served[index]) != without_cache_flags(fresh[index])]
    assert mismatches == []
    # The same entries with their orbits, through SteadyState (same keys as the points).
    assert [a.cache_key for a in served_steady] == [served[i].cache_key for i in range(len(values))]
    assert all(a.cache_hit for a in served_steady) and not any(a.cache_hit for a in fresh_steady)
    assert all(len(a.orbit.samples.t_s) > 0 for a in served_steady)
    assert [without_cache_flags(a) for a in served_steady] == [
        without_cache_flags(a) for a in fresh_steady]
    # Every row that survived is served (none was dropped as corrupt, none is missing).
    assert hits == rows, f"{rows} rows in the file but {hits} points served from it"
    assert "dropping entry" not in server.log_text()
    print(f"{KILLS} SIGKILLs mid-sweep; {rows} entries survived, all served and equal to "
          f"a fresh computation; integrity_check ok")
