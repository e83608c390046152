"""One BLAS thread for the planner's numerical work, scoped to it.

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

from threadpoolctl import threadpool_limits


def one_blas_thread(f):
    """``f`` run with the BLAS libraries limited to one thread (restored after)."""
    @functools.wraps(f)
    def run(*args, **kwargs):
        with threadpool_limits(limits=1, user_api="blas"):
            return f(*args, **kwargs)
    return run
