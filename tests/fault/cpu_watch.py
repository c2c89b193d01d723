"""Per-thread CPU time of a process, from /proc/PID/task/TID/schedstat (nanoseconds on
the CPU, the kernel's own accounting), to see when a server's workers stop computing."""

import os
import time


def thread_cpu_ns(pid):
    """{tid: nanoseconds on CPU so far} for every thread of `pid`."""
    result = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            with open(f"/proc/{pid}/task/{tid}/schedstat", encoding="ascii") as stat:
                result[int(tid)] = int(stat.read().split()[0])
        except (OSError, ValueError, IndexError):
            pass  # the thread ended meanwhile
    return result


def thread_state(pid, tid):
    """The scheduler state letter (R running, S sleeping, ...) of one thread."""
    with open(f"/proc/{pid}/task/{tid}/stat", encoding="ascii") as stat:
        return stat.read().rsplit(")", 1)[1].split()[0]


def busy_threads(pid, window_s=0.3, min_share=0.2):
    """Threads that were on a CPU at least `min_share` of a `window_s` window: the
    workers of a running computation (gRPC's threads are nearly idle meanwhile)."""
    before = thread_cpu_ns(pid)
    start = time.monotonic()
    time.sleep(window_s)
    after = thread_cpu_ns(pid)
    elapsed_ns = (time.monotonic() - start) * 1e9
    return sorted(tid for tid in after
                  if (after[tid] - before.get(tid, after[tid])) >= min_share * elapsed_ns)


def time_until_idle(pid, tids, since, watch_s=0.5, poll_s=0.0005):
    """Seconds from `since` (a time.monotonic() value) until `tids` last gained CPU
    time, watched for `watch_s` after `since`: the time their CPU was released.

    A sample that shows more CPU time than the one before proves the threads ran
    between the two; the last such sample bounds the release from above (to within one
    poll interval). Also returns the threads' states at the end of the watch."""
    previous = sum(thread_cpu_ns(pid).get(tid, 0) for tid in tids)
    last_gain = since
    while True:
        now = time.monotonic()
        current = sum(thread_cpu_ns(pid).get(tid, 0) for tid in tids)
        if current > previous:
            last_gain = now
        previous = current
        if now - since >= watch_s:
            break
        time.sleep(poll_s)
    states = {tid: thread_state(pid, tid) for tid in tids}
    return max(0.0, last_gain - since), states
