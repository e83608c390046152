"""``smplan bench``: batch runs of problems, seeds, sweeps and search variants.

Each finished job appends one JSON line to the results file at once (flushed and fsynced), so
a crash, a hang or a kill of the runner or of a worker never loses another job's record, and a
rerun with the same output skips every job already recorded. Jobs run in local worker
processes (``--jobs N``) or on a Dask distributed cluster (``--scheduler ADDR``).
"""
from __future__ import annotations

import copy
import hashlib
import itertools
import json
import logging
import multiprocessing as mp
import multiprocessing.connection
import os
import socket
import subprocess
import time
from collections import deque
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from .. import __version__
from ..api import load, solve
from ..core.errors import InputError
from ..core.threads import set_eval_threads, share_of_cores
from ..core.validate import Reader
from ..core.yamlio import load_yaml
from ..search.algorithm import VARIANTS
from .generate import GENERATORS

log = logging.getLogger(__name__)

# A job past its timeout by this much is killed by the local runner (s).
HARD_KILL_GRACE_S = 10.0
DEFAULT_TIMEOUT_S = 60.0


class SuiteError(InputError):
    """A suite file is invalid."""


@dataclass(frozen=True)
class Suite:
    name: str
    file: Path
    jobs: tuple[dict, ...]


def load_suite(path: Path | str) -> Suite:
    """A suite file, or a folder whose problem files each become one job per seed."""
    path = Path(path)
    if path.is_dir():
        files = sorted(p for p in path.glob("*.yaml"))
        if not files:
            raise SuiteError("no problem files (*.yaml) in this folder", file=str(path))
        jobs = [_job(path.name, str(f.resolve()), None, {}, None, 0, "smplan", DEFAULT_TIMEOUT_S)
                for f in files]
        return Suite(path.name, path, tuple(jobs))
    data, marks = load_yaml(path, SuiteError)
    r = Reader(data, (), marks, SuiteError)
    r.only(("smplan_suite", "name", "timeout", "seeds", "variants", "jobs"),
           required=("smplan_suite", "jobs"))
    if r.int("smplan_suite") != 1:
        raise r.error("unsupported suite format; this smplan reads format 1", "smplan_suite")
    name = r.str("name", default=path.stem)
    timeout = r.number("timeout", DEFAULT_TIMEOUT_S, positive=True)
    seeds = _ints(r, "seeds", [0])
    variants = _variants(r, ["smplan"])
    jobs = []
    for e in r.items("jobs"):
        e.only(("problem", "generate", "family", "seeds", "variants", "sweep", "params",
                "count", "timeout"))
        if e.has("problem") == e.has("generate"):
            raise e.error("give exactly one of 'problem' (a file) or 'generate' (a generator)")
        e_seeds = _ints(e, "seeds", seeds)
        e_variants = _variants(e, variants)
        e_timeout = e.number("timeout", timeout, positive=True)
        if e.has("problem"):
            prob = (path.parent / e.str("problem")).resolve()
            if not prob.is_file():
                raise e.error(f"problem file not found: {e.str('problem')}", "problem")
            family = e.str("family", default=prob.stem)
            grid = _grid(e, "sweep")
            for over in grid:
                for seed, var in itertools.product(e_seeds, e_variants):
                    jobs.append(_job(family, str(prob), None, over, None, seed, var, e_timeout))
        else:
            gen = e.str("generate", choices=list(GENERATORS))
            family = e.str("family", default=gen)
            count = e.int("count", 1, minimum=1)
            for params in _grid(e, "params"):
                for g, seed, var in itertools.product(range(count), e_seeds, e_variants):
                    jobs.append(_job(family, None, gen, {}, {**params, "gen_seed": g}, seed,
                                     var, e_timeout))
    return Suite(name, path, tuple(jobs))


def _ints(r: Reader, key: str, default: list[int]) -> list[int]:
    v = r.raw(key, default)
    if not isinstance(v, list) or not v or not all(isinstance(x, int) and x >= 0 for x in v):
        raise r.error("expected a list of seeds (integers >= 0)", key)
    return v


def _variants(r: Reader, default: list[str]) -> list[str]:
    v = r.raw("variants", default)
    bad = [x for x in v if x not in VARIANTS] if isinstance(v, list) else [v]
    if bad or not v:
        raise r.error(f"unknown variant {bad[0]!r}; variants are {', '.join(VARIANTS)}"
                      if bad else "needs at least one variant", "variants")
    return v


def _grid(r: Reader, key: str) -> list[dict]:
    if not r.has(key):
        return [{}]
    sub = r.sub(key)
    keys = list(sub.data)
    for k in keys:
        if not isinstance(sub.data[k], list) or not sub.data[k]:
            raise sub.error("expected a non-empty list of values to sweep", k)
    return [dict(zip(keys, vals)) for vals in itertools.product(*(sub.data[k] for k in keys))]


def _job(family, problem, generate, overrides, params, seed, variant, timeout) -> dict:
    ident = json.dumps([problem and Path(problem).name, generate, overrides, params, seed,
                        variant], sort_keys=True)
    return {"id": hashlib.sha1(ident.encode()).hexdigest()[:16], "family": family,
            "problem": problem, "generate": generate, "overrides": overrides,
            "params": params, "seed": seed, "variant": variant, "timeout_s": timeout}


# --- running one job (in a worker) --------------------------------------------------------

def apply_overrides(data: dict, overrides: dict) -> dict:
    """Set dotted paths in problem data: ``objects.NAME.key`` picks an object by name,
    integers index lists; ``objects.NAME: null`` removes an object, a mapping adds or replaces
    it."""
    data = copy.deepcopy(data)
    for path, value in overrides.items():
        parts = path.split(".")
        node = data
        for i, p in enumerate(parts):
            last = i == len(parts) - 1
            if isinstance(node, list) and node and isinstance(node[0], dict) and "name" in node[0] \
                    and not p.isdigit():
                idx = next((j for j, o in enumerate(node) if o.get("name") == p), None)
                if last:
                    if idx is not None:
                        node.pop(idx)
                    if value is not None:
                        node.append({"name": p, **value})
                    break
                if idx is None:
                    raise KeyError(f"override {path}: no object named {p}")
                node = node[idx]
            elif isinstance(node, list):
                if last:
                    node[int(p)] = value
                else:
                    node = node[int(p)]
            elif last:
                node[p] = value
            else:
                node = node.setdefault(p, {})
    return data


def problem_data(job: dict) -> tuple[Path, dict]:
    if job["generate"]:
        params = dict(job["params"])
        return Path("generated.yaml"), GENERATORS[job["generate"]](**params)
    path = Path(job["problem"])
    data, _ = load_yaml(path)
    return path, apply_overrides(data, job["overrides"])


def run_job(job: dict) -> dict:
    """Plan one job and return its record. Ordinary failures are statuses in the record."""
    t0 = time.monotonic()
    rec = _base_record(job)
    try:
        path, data = problem_data(job)
        problem = load(path, job["seed"], data=data)
        rec["parameters"].update(_derived(problem))
        out = solve(problem, job["timeout_s"], None, str(path), t0, job["variant"])
    except InputError as exc:
        return {**rec, "status": "bad_input", "exit_code": 31, "error": str(exc),
                "time_s": time.monotonic() - t0}
    except Exception as exc:   # a bug in one job must not stop the others: record it
        log.exception("job %s failed", job["id"])
        return {**rec, "status": "error", "exit_code": 35,
                "error": f"{type(exc).__name__}: {exc}", "time_s": time.monotonic() - t0}
    s = out.plan["stats"]
    mech = out.plan.get("mechanics") or {}
    return {**rec, "status": out.status.value, "exit_code": out.exit_code,
            "time_s": out.timings["total_s"], "stages": out.timings,
            "nodes": s["nodes_expanded"], "solves": s["solves"], "restarts": s["restarts"],
            "force_margin": mech.get("force_margin"), "hand_force_N": mech.get("hand_force_N")}


def _derived(problem) -> dict:
    fixed = [o for o in problem.objects if o.fixed]
    return {"n_objects": sum(not o.fixed for o in problem.objects),
            "load_mass_kg": fixed[0].mass_kg if fixed else None}


def _base_record(job: dict) -> dict:
    return {"job_id": job["id"], "family": job["family"],
            "problem": job["problem"] or f"generate:{job['generate']}",
            "parameters": {**job["overrides"], **(job["params"] or {})}, "seed": job["seed"],
            "variant": job["variant"], "smplan_version": __version__,
            "git_revision": git_revision(), "host": socket.gethostname(), "pid": os.getpid()}


def failed_record(job: dict, status: str, error: str, time_s: float) -> dict:
    return {**_base_record(job), "status": status, "exit_code": 35, "error": error,
            "time_s": time_s}


_GIT: list[str] = []


def git_revision() -> str:
    """The checkout smplan runs from (an editable install), else the one the bench is run in
    (a non-editable install lives in site-packages, outside any repository)."""
    if not _GIT:
        rev = "unknown"
        for where in (Path(__file__).resolve().parent, Path.cwd()):
            try:
                out = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True,
                                     text=True, cwd=where, timeout=5)
            except (OSError, subprocess.SubprocessError):
                continue
            if out.returncode == 0:
                rev = out.stdout.strip()
                break
        _GIT.append(rev)
    return _GIT[0]


# --- the results file ---------------------------------------------------------------------

# Statuses that describe the run, not the problem: a rerun tries those jobs again.
RETRIED = ("crashed", "killed", "worker_killed")


def latest(records: list[dict]) -> list[dict]:
    """The last record of each job, in first-seen order."""
    last = {}
    for r in records:
        last[r["job_id"]] = r
    return list(last.values())


class Results:
    """Append-only JSONL: one record per finished job, durable as soon as it is written."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.records = read_records(self.path) if self.path.exists() else []
        self._f = open(self.path, "a", encoding="utf-8")

    def done(self) -> set[str]:
        """Jobs a rerun skips: those with an answer. A job whose worker crashed or was killed
        has a record saying so, and runs again."""
        return {r["job_id"] for r in self.records if r["status"] not in RETRIED}

    def add(self, rec: dict) -> None:
        self._f.write(json.dumps(rec, sort_keys=True) + "\n")
        self._f.flush()
        os.fsync(self._f.fileno())
        self.records.append(rec)

    def close(self) -> None:
        self._f.close()


def read_records(path: Path) -> list[dict]:
    out = []
    for i, line in enumerate(Path(path).read_text().splitlines(), 1):
        if not line.strip():
            continue
        try:
            out.append(json.loads(line))
        except json.JSONDecodeError:
            # A line cut short by a kill mid-write: that job simply runs again.
            log.warning("%s:%d: incomplete record skipped", path, i)
    return out


# --- runners ------------------------------------------------------------------------------

def _worker_main(conn, threads: int) -> None:
    set_eval_threads(threads)
    while True:
        job = conn.recv()
        if job is None:
            return
        conn.send(run_job(job))


def run_local(jobs: list[dict], n: int, on_record: Callable[[dict], None]) -> None:
    """N forked worker processes fed one job at a time. A worker that dies mid-job is recorded
    as ``crashed``; one past its job's timeout by HARD_KILL_GRACE_S is killed and recorded as
    ``killed``; either way it is replaced and the run goes on."""
    ctx = mp.get_context("fork")
    pending = deque(jobs)
    workers: list[dict] = []

    def spawn() -> dict:
        parent, child = ctx.Pipe()
        p = ctx.Process(target=_worker_main, args=(child, threads), daemon=True)
        p.start()
        child.close()
        return {"proc": p, "conn": parent, "job": None, "t": 0.0}

    count = max(1, min(n, len(jobs)))
    threads = share_of_cores(count)         # each worker's scoring threads
    workers = [spawn() for _ in range(count)]
    try:
        while pending or any(w["job"] for w in workers):
            for i, w in enumerate(workers):
                if w["job"] is None and pending:
                    if not w["proc"].is_alive():       # died while idle: nothing lost
                        workers[i] = w = spawn()
                    w["job"], w["t"] = pending.popleft(), time.monotonic()
                    w["conn"].send(w["job"])
            busy = [w for w in workers if w["job"]]
            mp.connection.wait([w["conn"] for w in busy] + [w["proc"].sentinel for w in busy],
                               timeout=0.5)
            for i, w in enumerate(workers):
                job = w["job"]
                if job is None:
                    continue
                elapsed = time.monotonic() - w["t"]
                if w["conn"].poll():
                    try:
                        rec = w["conn"].recv()
                    except EOFError:
                        rec = None
                    if rec is not None:
                        w["job"] = None
                        on_record(rec)
                        continue
                if not w["proc"].is_alive():
                    code = w["proc"].exitcode
                    on_record(failed_record(job, "crashed", f"worker died (exit code {code})",
                                            elapsed))
                    workers[i] = spawn()
                elif elapsed > job["timeout_s"] + HARD_KILL_GRACE_S:
                    w["proc"].kill()
                    w["proc"].join()
                    on_record(failed_record(job, "killed", f"no answer {elapsed:.0f} s after "
                                            f"start (timeout {job['timeout_s']:g} s)", elapsed))
                    workers[i] = spawn()
    finally:
        for w in workers:
            if w["proc"].is_alive():
                try:
                    w["conn"].send(None)
                except (BrokenPipeError, OSError):
                    pass
                w["proc"].join(timeout=2)
                if w["proc"].is_alive():
                    w["proc"].kill()


def run_dask(jobs: list[dict], address: str, on_record: Callable[[dict], None]) -> None:
    """The same jobs on a Dask distributed cluster. A worker that dies mid-job surfaces as
    KilledWorker once the scheduler's ``allowed-failures`` retries are spent (set it to 0 to
    record the first death); the job is recorded as ``worker_killed`` and the run goes on."""
    from distributed import Client, as_completed
    from distributed.scheduler import KilledWorker
    with Client(address, timeout=30) as client:
        started = time.monotonic()
        futures = {client.submit(run_job, job, key=f"smplan-job-{job['id']}", pure=False):
                   job for job in jobs}
        for fut in as_completed(futures):
            job = futures[fut]
            try:
                rec = fut.result()
            except KilledWorker as exc:
                rec = failed_record(job, "worker_killed", str(exc), time.monotonic() - started)
            except Exception as exc:   # a lost or cancelled future: record, go on
                rec = failed_record(job, "error", f"{type(exc).__name__}: {exc}",
                                    time.monotonic() - started)
            on_record(rec)
