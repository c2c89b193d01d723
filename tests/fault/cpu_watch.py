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


def busy_threads(pid, window_s=0.3, min_share=0.05, relative=0.25):
    """The threads computing for a running call: those with at least `relative` of the
    busiest thread's CPU time over a `window_s` window, provided the busiest one was on
    a CPU at least `min_share` of it. (gRPC's own threads use around 1% meanwhile; on
    a loaded machine the workers may get well under a full CPU each, hence the
    relative rule.)"""
    before = thread_cpu_ns(pid)
    start = time.monotonic()
    time.sleep(window_s)
    after = thread_cpu_ns(pid)
    elapsed_ns = (time.monotonic() - start) * 1e9
    used = {tid: after[tid] - before.get(tid, after[tid]) for tid in after}
    busiest = max(used.values(), default=0)
    if busiest < min_share * elapsed_ns:
        return []
    return sorted(tid for tid, ns in used.items() if ns >= relative * busiest)


def cpu_ns(pid, tids):
    """Total CPU time of `tids` so far."""
    times = thread_cpu_ns(pid)
    return sum(times.get(tid, 0) for tid in tids)


def time_until_idle(pid, tids, since, before_ns, watch_s=0.5, poll_s=0.0005):
    """Seconds from `since` (a time.monotonic() value) until `tids` last gained CPU
    time, watched for `watch_s` after `since`: the time their CPU was released.
    `before_ns` is cpu_ns(pid, tids) read just before `since`, so that work done
    between the event and the first sample counts too.

    A sample that shows more CPU time than the one before proves the threads ran
    between the two; the last such sample bounds the release from above (to within one
    poll interval). Also returns the threads' states at the end of the watch."""
    previous = before_ns
    last_gain = since
    while True:
        now = time.monotonic()
        current = cpu_ns(pid, tids)
        if current > previous:
            last_gain = now
        previous = current
        if now - since >= watch_s:
            break
        time.sleep(poll_s)
    states = {tid: thread_state(pid, tid) for tid in tids}
    return max(0.0, last_gain - since), states
