"""Threads: one BLAS thread for the planner's numerical work, scoped to it; and how many
threads a batch of independent evaluations may split over (``eval_threads``).

Its matrices are small (an LM step's normal equations over tens of variables), where
OpenBLAS's threads cost more than they give; and where several solves run at once (the test
suite's workers, ``smplan bench -j N``, a Dask worker's processes) those threads spin while
they wait and take the other processes' cores. Measured on a 2-core machine: two searches
of the weak-arm example at once (``smplan solve examples/weak_arm_torque_bound.yaml``, twice
in parallel) took 181 s each with OpenBLAS's default threads (one per core) and 47-49 s with
one (``OPENBLAS_NUM_THREADS=1``); one alone took 52.7 s with the default.

Through threadpoolctl rather than the environment variable: that one counts only if it is
set before numpy is first imported, which a library caller has usually done already, and it
would hold for the caller's own work too; the limit here holds while the planner runs and is
lifted after. It is one setting of the library for the whole process: where solves run in
several threads of one process, the first to end lifts it for the others. (``smplan bench``
runs one solve per process, and its Dask path one per worker thread where the workers have
one thread, as its tests start them.)
"""
from __future__ import annotations

import functools
import os

from threadpoolctl import threadpool_limits

from .errors import InputError

# The most threads a batch of evaluations (a node's scored candidates, ``_Compiled.batch_E``)
# is split over.
MAX_EVAL_THREADS = 4
_eval_threads: int | None = None


def one_blas_thread(f):
    """``f`` run with the BLAS libraries limited to one thread (restored after)."""
    @functools.wraps(f)
    def run(*args, **kwargs):
        with threadpool_limits(limits=1, user_api="blas"):
            return f(*args, **kwargs)
    return run


def eval_threads() -> int:
    """Threads for a batch of independent evaluations: ``set_eval_threads``'s, else the
    environment's SMPLAN_EVAL_THREADS, else the cores this process may run on, at most
    MAX_EVAL_THREADS (measured on 2 cores: 2592 scored candidates of the 50 kg example's goal
    model in 0.36-0.39 s on two threads against 0.58-0.61 s on one, the same numbers)."""
    if _eval_threads is not None:
        return _eval_threads
    env = os.environ.get("SMPLAN_EVAL_THREADS")
    if env is not None:
        if not env.isdigit() or int(env) < 1:
            # Bad input like a file's: exit 31 with the key named, not an internal error.
            raise InputError(f"must be a positive integer, got {env!r}", file="environment",
                             key="SMPLAN_EVAL_THREADS")
        return int(env)
    return share_of_cores(1)


def cores() -> int:
    """The cores this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def share_of_cores(processes: int) -> int:
    """Threads for each of ``processes`` solving at once on this machine's cores."""
    return max(1, min(MAX_EVAL_THREADS, cores() // max(1, processes)))


def set_eval_threads(n: int | None) -> None:
    """Hold ``eval_threads`` at n (None: back to its default): where several solves run at
    once on a machine (``smplan bench -j N``'s workers), each takes its share of the cores."""
    global _eval_threads
    _eval_threads = None if n is None else max(1, int(n))
