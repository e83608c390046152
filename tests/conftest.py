import copy
import dataclasses
import json
import os
from pathlib import Path

import pytest
from click.testing import CliRunner
from filelock import FileLock
from threadpoolctl import threadpool_limits

from planner.cli import main
from planner.core.threads import set_eval_threads, share_of_cores

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"

# Examples whose solve (an exhausted search, 20-50 s) several tests read through ``solved``:
# their tests are one xdist group (``--dist loadgroup``, pyproject.toml), so one worker solves
# each once; elsewhere each worker that ran one of them solved it again.
SHARED = ("weak_arm_torque_bound", "krang_lever_500kg_no_design")


def shared(name: str):
    """The mark that puts a test reading ``solved(name)`` on the worker that solves it."""
    assert name in SHARED, name
    return pytest.mark.xdist_group(name)


@pytest.fixture(autouse=True, scope="session")
def threads_of_a_worker():
    """BLAS at one thread for the whole session, as ``api.solve`` runs (planner/core/threads.py:
    two processes each with OpenBLAS's default threads ran a search 3.7x slower): tests call
    the search, the certificates and the polish below it too. The limit holds for the BLAS
    libraries loaded when it is set: numpy's is, by the test modules' imports. The scoring
    threads (``eval_threads``) shared out between xdist's workers, as ``smplan bench -j N``
    shares them between its jobs."""
    with threadpool_limits(limits=1, user_api="blas"):
        workers = int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1"))
        set_eval_threads(share_of_cores(workers))
        yield
        set_eval_threads(None)


@pytest.fixture
def run():
    """Run the smplan CLI in-process; returns the click Result (stdout, stderr apart)."""

    def _run(*args):
        return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)
    return _run


@pytest.fixture(scope="session")
def solved():
    """``solved(name, seed=0)``: the Outcome of ``solve_file(examples/<name>.yaml, seed)``,
    solved once per session however many tests read it (a solve is deterministic for a problem
    and seed: tests/test_search.py and test_structures.py check that with solves of their
    own). Each call hands out its own deep copy of the plan, so a test may change it freely;
    the search result (model, design, attempts) is shared and must only be read."""
    from planner.api import solve_file
    cache = {}

    def get(name: str, seed: int = 0):
        key = (name, seed)
        if key not in cache:
            cache[key] = solve_file(EXAMPLES / f"{name}.yaml", seed=seed)
        out = cache[key]
        return dataclasses.replace(out, plan=copy.deepcopy(out.plan),
                                   timings=dict(out.timings))
    return get


@pytest.fixture(scope="session")
def solved_plan(solved, tmp_path_factory, worker_id):
    """``solved_plan(name, seed=0)``: the plan of ``solved(name, seed)`` as its JSON reads
    back, solved once for the whole run: xdist's workers share it through a file, the first to
    ask solving it under a lock (pytest-xdist's own recipe for a fixture run once), where
    ``solved`` solves once per worker (measured: 80 s of the suite's CPU were examples solved
    on both workers, the prism lever's 33 s twice). Each call reads its own copy."""
    from planner.output.plan_file import dumps
    if worker_id == "master":           # no xdist: the session's own cache is the run's
        return lambda name, seed=0: json.loads(dumps(solved(name, seed).plan))
    root = tmp_path_factory.getbasetemp().parent        # this run's, shared by its workers

    def get(name: str, seed: int = 0):
        path = root / f"solved-{name}-{seed}.json"
        with FileLock(f"{path}.lock"):
            if not path.is_file():
                path.write_text(dumps(solved(name, seed).plan))
        return json.loads(path.read_text())
    return get
