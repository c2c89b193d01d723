"""A damaged, read-only or full cache never reaches a client: damaged entries are
detected and recomputed, and a cache location that cannot be written leaves the server
serving, with a warning.

"Full" and "read-only" are real file systems: a tmpfs mounted small, or remounted
read-only (root cannot write to those either, unlike a chmod'ed directory). Without
the privilege to mount, those two tests skip and say so.
"""

import contextlib
import hashlib
import os
import sqlite3
import subprocess

import pytest

from fault_support import (KillableServer, pb, server_binary, steady_request, stub,
                           without_cache_flags)

RATIOS = [0.5, 0.8, 0.996, 1.3, 2.0]


def steady(address, ratios, samples_per_period=256):
    channel, gearrattle = stub(address)
    with channel:
        return [gearrattle.SteadyState(steady_request(r, samples_per_period), timeout=60)
                for r in ratios]


def healthy(address):
    channel, _ = stub(address)
    with channel:
        return channel.unary_unary("/grpc.health.v1.Health/Check")(b"", timeout=10) == b"\x08\x01"


@pytest.fixture(scope="module")
def fresh(tmp_path_factory):
    """Answers computed by a server with an empty cache, for comparison."""
    directory = tmp_path_factory.mktemp("fresh")
    server = KillableServer(server_binary(), str(directory / "c.sqlite"),
                            str(directory / "server.log"), extra_args=["--cache-entries", "0"])
    with server:
        answers = steady(server.address, RATIOS) + steady(server.address, RATIOS[:1], 2048)
    assert not any(answer.cache_hit for answer in answers)
    return {ratio: answer for ratio, answer in zip(RATIOS + ["big"], answers)}


def same_as_fresh(answers, fresh, ratios):
    return [without_cache_flags(answer) == without_cache_flags(fresh[ratio])
            for answer, ratio in zip(answers, ratios)]


def make_server(directory, cache_path, *extra):
    # No memory tier: every lookup goes to SQLite, so the file is what is tested.
    return KillableServer(server_binary(), str(cache_path), str(directory / "server.log"),
                          extra_args=["--cache-entries", "0", *extra])


def fill(directory, cache_path):
    server = make_server(directory, cache_path)
    with server:
        steady(server.address, RATIOS)


def test_damaged_entries_are_dropped_and_recomputed(tmp_path, fresh):
    cache = tmp_path / "c.sqlite"
    fill(tmp_path, cache)
    connection = sqlite3.connect(cache)
    keys = [row[0] for row in connection.execute("SELECT key FROM entries ORDER BY key")]
    assert len(keys) == len(RATIOS)
    # A flipped byte (checksum mismatch), a value that is not a result but carries a
    # matching checksum, and an entry of another schema version.
    value = connection.execute("SELECT value FROM entries WHERE key = ?", (keys[0],)).fetchone()[0]
    flipped = bytes([value[0] ^ 0xFF]) + value[1:]
    connection.execute("UPDATE entries SET value = ? WHERE key = ?", (flipped, keys[0]))
    garbage = b"\xff\x01 not a steady state"
    connection.execute("UPDATE entries SET value = ?, checksum = ? WHERE key = ?",
                       (garbage, hashlib.sha256(garbage).hexdigest(), keys[1]))
    connection.execute("UPDATE entries SET schema = 99 WHERE key = ?", (keys[2],))
    connection.commit()
    connection.close()

    server = make_server(tmp_path, cache)
    with server:
        first = steady(server.address, RATIOS)
        second = steady(server.address, RATIOS)
    damaged = {keys[0], keys[1], keys[2]}
    assert all(same_as_fresh(first, fresh, RATIOS)) and all(same_as_fresh(second, fresh, RATIOS))
    assert [a.cache_hit for a in first] == [a.cache_key not in damaged for a in first]
    assert all(a.cache_hit for a in second), "recomputed entries are stored again"
    log = server.log_text()
    assert "checksum mismatch" in log and "schema 99, expected" in log and "does not decode" in log


def test_a_file_damaged_inside_is_detected_and_its_entries_recomputed(tmp_path, fresh):
    cache = tmp_path / "c.sqlite"
    fill(tmp_path, cache)
    size = os.path.getsize(cache)
    page = 4096
    assert size >= 4 * page
    with open(cache, "r+b") as damaged:  # garbage in every page but the header's
        for offset in range(page, size, page):
            damaged.seek(offset + 64)
            damaged.write(os.urandom(512))
    server = make_server(tmp_path, cache)
    with server:
        answers = steady(server.address, RATIOS)
        assert healthy(server.address)
    assert all(same_as_fresh(answers, fresh, RATIOS))
    assert "[warning] cache sqlite:" in server.log_text()


def test_a_file_that_is_not_a_database_leaves_the_server_serving(tmp_path, fresh):
    cache = tmp_path / "c.sqlite"
    cache.write_bytes(os.urandom(64 * 1024))
    server = make_server(tmp_path, cache)
    with server:
        answers = steady(server.address, RATIOS)
        assert healthy(server.address)
        channel, gearrattle = stub(server.address)
        with channel:
            backend = gearrattle.Describe(pb.DescribeRequest(), timeout=10).cache_backend
    assert all(same_as_fresh(answers, fresh, RATIOS))
    assert "instead of sqlite:" in backend
    assert "falling back to the memory LRU" in server.log_text()


@contextlib.contextmanager
def tmpfs(path, size):
    path.mkdir()
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs (needs root): {mounted.stderr.strip()}")
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=False)


def test_a_read_only_cache_location_leaves_the_server_serving(tmp_path, fresh):
    with tmpfs(tmp_path / "ro", "4m") as directory:
        cache = directory / "c.sqlite"
        fill(tmp_path, cache)
        subprocess.run(["mount", "-o", "remount,ro", str(directory)], check=True)
        server = make_server(tmp_path, cache)
        with server:
            answers = steady(server.address, RATIOS)
            assert healthy(server.address)
        assert all(same_as_fresh(answers, fresh, RATIOS))
        log = server.log_text()
        assert "falling back to the memory LRU" in log and "instead of sqlite:" in log


def test_a_full_cache_location_leaves_the_server_serving(tmp_path, fresh):
    # 160 KiB holds the empty database and its WAL but not many 65 KB results
    # (samples_per_period 2048), so writes soon fail with SQLITE_FULL.
    with tmpfs(tmp_path / "full", "160k") as directory:
        cache = directory / "c.sqlite"
        server = make_server(tmp_path, cache)
        ratios = [0.5 + 0.01 * k for k in range(12)]
        with server:
            answers = steady(server.address, ratios, samples_per_period=2048)
            again = steady(server.address, RATIOS[:1], samples_per_period=2048)
            assert healthy(server.address)
        log = server.log_text()
    assert all(not a.cache_hit for a in answers)
    assert without_cache_flags(again[0]) == without_cache_flags(fresh["big"])
    assert "database or disk is full" in log
