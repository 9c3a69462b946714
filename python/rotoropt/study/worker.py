"""What every task does first on a Dask worker process (docs/studies.md, "Cost").

A Dask nanny starts its worker with MALLOC_TRIM_THRESHOLD_=65536 (distributed's
`nanny.pre-spawn-environ`, to hand freed memory back to the system). In glibc a trim threshold set
so also fixes the mmap threshold at its 128 KiB default, so every larger matrix of an analysis is
mapped and unmapped with page faults each time, and each freed block above 64 KiB is trimmed.
Measured on the 20-element box beam: an analysis takes 1.45× as long on such a worker as in a plain
process. prepare_worker sets both thresholds to 32 MiB (glibc's largest mmap threshold) once per
process, through mallopt, where that variable is set, which brings the time back to the plain
process's. The memory a worker holds grows by at most those 32 MiB of untrimmed heap.
"""
from __future__ import annotations

import ctypes
import os

M_TRIM_THRESHOLD = -1  # glibc <malloc.h>
M_MMAP_THRESHOLD = -3
THRESHOLD = 32 << 20  # bytes: the largest mmap threshold glibc takes on a 64-bit system

_prepared = False


def prepare_worker():
    global _prepared
    if _prepared:
        return
    _prepared = True
    if "MALLOC_TRIM_THRESHOLD_" not in os.environ:  # glibc's own dynamic thresholds: leave them
        return
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:  # not glibc: nothing to undo
        return
    libc.mallopt(M_TRIM_THRESHOLD, THRESHOLD)
    libc.mallopt(M_MMAP_THRESHOLD, THRESHOLD)


def dask_setup(worker=None):
    """`dask worker ADDRESS --preload rotoropt.study.worker` (and the local default's workers): the
    malloc thresholds set and every kind's module and the core imported when the worker starts, so
    that a study's first task on it does not pay for them; and the worker's statistical profiler
    stopped. That profiler samples every thread's Python stack every 10 ms
    (`distributed.worker.profile.interval`). It cannot see into the core's C++, where a task spends
    its time, and with a worker on each core its wake-ups cost the analyses: measured on the
    64-point sweep of scripts/bench_study.sh (20 elements, 2 workers on 2 cores), the tasks took
    0.583 of one worker's time with it and 0.547–0.552 without."""
    prepare_worker()
    for name in ("profile", "profile-cycle"):
        callback = getattr(worker, "periodic_callbacks", {}).pop(name, None)
        if callback is not None:
            callback.stop()
    import rotoropt.study.montecarlo  # noqa: F401  (each imports rotoropt._core)
    import rotoropt.study.multistart  # noqa: F401
    import rotoropt.study.sweep  # noqa: F401
