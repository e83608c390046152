"""smplan bench: suites, durable records, resume, crashes, Dask, reports."""
import json
import multiprocessing as mp
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from conftest import EXAMPLES, ROOT
from planner import bench
from planner.bench import report

def _suite(tmp_path, text):
    p = tmp_path / "suite.yaml"
    p.write_text(text)
    return p


def test_suite_expands_sweeps_seeds_and_variants(tmp_path):
    s = bench.load_suite(_suite(tmp_path, f"""
smplan_suite: 1
seeds: [0, 1]
jobs:
  - problem: {EXAMPLES / 'krang_lever_50kg.yaml'}
    sweep:
      objects.load.mass: [20, 60, 100]
      objects.block2: [null]
  - generate: random_lever
    params: {{n_objects: [2, 5]}}
    count: 2
    variants: [smplan, naive]
"""))
    assert len(s.jobs) == 3 * 2 + 2 * 2 * 2 * 2
    assert len({j["id"] for j in s.jobs}) == len(s.jobs)


def test_overrides_address_objects_by_name():
    data = {"objects": [{"name": "load", "mass": 50}, {"name": "b", "mass": 1}]}
    out = bench.apply_overrides(data, {"objects.load.mass": 70, "objects.b": None,
                                       "objects.c": {"from": "cinder_block"}})
    assert out["objects"] == [{"name": "load", "mass": 70}, {"name": "c", "from": "cinder_block"}]
    assert data["objects"][0]["mass"] == 50


def test_bad_suite_is_exit_31(tmp_path, run):
    res = run("bench", _suite(tmp_path, "smplan_suite: 1\njobs:\n  - problem: nope.yaml\n"),
              "-o", tmp_path / "r.jsonl")
    assert res.exit_code == 31 and "problem file not found: nope.yaml" in res.stderr


def test_folder_suite_runs_and_resumes(tmp_path, run):
    folder = tmp_path / "probs"
    folder.mkdir()
    for name in ("krang_lever_50kg.yaml", "krang_lever_100kg.yaml"):
        (folder / name).write_text((EXAMPLES / name).read_text())
    out = tmp_path / "r.jsonl"
    res = run("bench", folder, "-o", out, "-j", "2")
    assert res.exit_code == 0, res.stderr
    recs = bench.read_records(out)
    assert sorted(r["status"] for r in recs) == ["solved", "solved"]
    assert all(r["git_revision"] and r["smplan_version"] and r["stages"]["search_s"] > 0
               for r in recs)
    assert "success" in res.stdout and (tmp_path / "r.csv").exists()
    assert (tmp_path / "r_plots" / "time_vs_objects.png").exists()
    again = run("bench", folder, "-o", out, "-j", "2")
    assert "2 already in" in again.stderr and len(bench.read_records(out)) == 2


# Jobs that must be running when a test kills their worker wait on a named pipe the test
# holds: opening a FIFO for reading blocks until a writer comes, so the job is still running
# however slow or fast the machine is, and no timeout races the kill.
SHORT = EXAMPLES / "bridge_gap.yaml"      # an LP solve: a fraction of a second


def _fifo(tmp_path, name="blocked.yaml"):
    path = tmp_path / name
    os.mkfifo(path)
    return path


def _blocked_job(fifo):
    return bench._job("long", str(fifo), None, {}, None, 0, "smplan", 3600.0)


def _short_job(seed):
    return bench._job("short", str(SHORT), None, {}, None, seed, "smplan", 3600.0)


def _wait_for(cond, what, limit_s=600.0):
    # An upper bound against a hung test, not a timing assumption: the conditions awaited
    # here do not depend on the machine's speed.
    deadline = time.monotonic() + limit_s
    while not cond():
        assert time.monotonic() < deadline, f"gave up waiting for {what}"
        time.sleep(0.05)


def _feed(fifo, text):
    """Write ``text`` into the FIFO from a thread (the write blocks until a reader opens)."""
    def write():
        with open(fifo, "w") as f:
            f.write(text)
    t = threading.Thread(target=write, daemon=True)
    t.start()
    return t


def test_local_worker_killed_mid_job_is_recorded_and_the_run_goes_on(tmp_path):
    jobs = [_blocked_job(_fifo(tmp_path)), _short_job(0), _short_job(1), _short_job(2)]
    records = []
    t = threading.Thread(target=bench.run_local, args=(jobs, 2, records.append))
    t.start()
    _wait_for(lambda: len(records) == 3, "the three short jobs")
    # The blocked job's worker is the only one busy; idle workers die too, and lose nothing.
    for p in mp.active_children():
        os.kill(p.pid, signal.SIGKILL)
    t.join(600)
    assert not t.is_alive()
    statuses = {r["family"]: r["status"] for r in records}
    assert statuses["long"] == "crashed"
    assert "worker died" in next(r["error"] for r in records if r["family"] == "long")
    assert [r["status"] for r in records if r["family"] == "short"] == ["solved"] * 3


def test_killed_runner_loses_no_record_and_rerun_completes_the_rest(tmp_path):
    # A folder suite runs its files in name order: two finish, the third waits on the FIFO
    # while the test kills the runner, the fourth never starts.
    folder = tmp_path / "probs"
    folder.mkdir()
    text = SHORT.read_text()
    (folder / "a.yaml").write_text(text)
    (folder / "b.yaml").write_text(text)
    fifo = _fifo(folder, "c.yaml")
    (folder / "d.yaml").write_text(text)
    out = tmp_path / "r.jsonl"
    cmd = [sys.executable, str(ROOT / "cli.py"), "bench", str(folder), "-o", str(out), "-j", "1",
           "--no-plots"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True, cwd=ROOT)
    _wait_for(lambda: out.exists() and len(out.read_text().splitlines()) >= 2, "two records")
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    first = bench.read_records(out)
    assert [Path(r["problem"]).name for r in first] == ["a.yaml", "b.yaml"]
    writer = _feed(fifo, text)
    subprocess.run(cmd, check=True, capture_output=True, cwd=ROOT, timeout=600)
    writer.join(5)
    recs = bench.read_records(out)
    assert sorted(Path(r["problem"]).name for r in recs) == ["a.yaml", "b.yaml", "c.yaml",
                                                             "d.yaml"]
    assert all(r["status"] == "solved" for r in recs)
    assert recs[: len(first)] == first


def test_dask_localcluster_path_with_a_killed_worker(tmp_path):
    import dask
    from distributed import Client, LocalCluster
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}):
        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            jobs = [_blocked_job(_fifo(tmp_path)), _short_job(0), _short_job(1)]
            records = []
            t = threading.Thread(target=bench.run_dask,
                                 args=(jobs, cluster.scheduler_address, records.append))
            t.start()
            _wait_for(lambda: len(records) == 2, "the two short jobs")
            # Kill the worker still busy (with the blocked job).
            busy = {w for w, tasks in client.processing().items() if tasks}
            assert len(busy) == 1
            pids = client.run(os.getpid, workers=list(busy))
            for pid in pids.values():
                os.kill(pid, signal.SIGKILL)
            t.join(600)
            assert not t.is_alive()
    by = {r["family"]: r for r in records}
    assert by["long"]["status"] == "worker_killed"
    assert [r["status"] for r in records if r["family"] == "short"] == ["solved", "solved"]


def test_dask_path_through_the_cli(tmp_path, run):
    from distributed import LocalCluster
    suite = _suite(tmp_path, f"""
smplan_suite: 1
seeds: [0, 1]
jobs:
  - problem: {EXAMPLES / 'krang_lever_50kg.yaml'}
""")
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        res = run("bench", suite, "-o", tmp_path / "r.jsonl", "--scheduler",
                  cluster.scheduler_address, "--no-plots")
    assert res.exit_code == 0, res.stderr
    assert [r["status"] for r in bench.read_records(tmp_path / "r.jsonl")] == ["solved"] * 2


def test_compare_reports_ratios_and_status_changes(tmp_path, run):
    base = {"family": "f", "variant": "smplan", "problem": "p", "parameters": {}, "seed": 0}
    old = [{**base, "job_id": "a", "status": "solved", "time_s": 1.0},
           {**base, "job_id": "b", "status": "solved", "time_s": 4.0, "seed": 1}]
    new = [{**base, "job_id": "a", "status": "solved", "time_s": 2.0},
           {**base, "job_id": "b", "status": "timeout", "time_s": 8.0, "seed": 1}]
    for name, recs in (("old", old), ("new", new)):
        (tmp_path / f"{name}.jsonl").write_text("".join(json.dumps(r) + "\n" for r in recs))
    res = run("bench", "--compare", tmp_path / "old.jsonl", tmp_path / "new.jsonl")
    assert res.exit_code == 0
    assert "f (smplan): 2.00x over 2 jobs" in res.stdout
    assert "solved -> timeout" in res.stdout


def test_summary_and_variant_ratio():
    base = {"family": "f", "problem": "p", "parameters": {}, "seed": 0, "status": "solved"}
    recs = [{**base, "job_id": "1", "variant": "smplan", "time_s": 0.5, "force_margin": 0.4},
            {**base, "job_id": "2", "variant": "naive", "time_s": 5.0, "force_margin": 0.1}]
    assert report.variant_ratios(recs)["f"][0] == pytest.approx(10.0)
    assert "10.0x" in report.summary_table(recs)
