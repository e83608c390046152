"""The CLI in-process: list, validate, solve to stdout, explain."""
import json
import subprocess
import sys
import tomllib

import pytest

from conftest import EXAMPLES, ROOT, shared
from planner.output.plan_file import dumps


def test_list_shows_builtins(run):
    res = run("list")
    assert res.exit_code == 0
    for name in ("lever", "cinder_block", "lumber_2x4", "triangular_prism", "hex_log", "krang"):
        assert name in res.stdout


def test_solve_to_stdout_is_valid_json(run):
    res = run("solve", EXAMPLES / "krang_lever_100kg.yaml", "--quiet")
    assert res.exit_code == 0
    plan = json.loads(res.stdout)
    assert plan["format"] == "smplan/plan@1" and plan["status"] == "solved"
    rb = plan["robot"]
    assert rb["reach_ok"] and rb["torque_ok"] and rb["balance_ok"] and rb["clear_ok"]
    assert set(rb["joints"]) == set(rb["joint_torques_Nm"]) == set(rb["torque_limits_Nm"])


def test_validate_accepts_builtin_files(run):
    for f in [ROOT / "domains" / "lever.yaml", ROOT / "objects" / "cinder_block.yaml",
              ROOT / "planner" / "robots" / "krang.yaml", EXAMPLES / "krang_lever_50kg.yaml"]:
        res = run("validate", f)
        assert res.exit_code == 0, res.stderr


def _imported(argv: list[str], cwd) -> tuple[int, set[str]]:
    """The exit code of ``smplan ARGV`` run in a fresh interpreter and the modules it had
    imported by then."""
    code = ("import sys\nfrom planner.cli import command\nsys.argv = ['smplan'] + %r\n"
            "try:\n    command()\nexcept SystemExit as e:\n    code = e.code or 0\n"
            "print(code, ' '.join(sorted(sys.modules)))" % argv)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         cwd=cwd, check=True).stdout.strip().splitlines()[-1].split()
    return int(out[0]), set(out[1:])


# Imports were most of these commands' time: `smplan validate plan.json` took 1.8-2.0 s and
# `smplan explain plan.json` 2.0 s when reading a plan imported the plan's builder.
@pytest.mark.parametrize("command,heavy", [
    (["--help"], ["trimesh", "scipy", "casadi", "mujoco", "matplotlib", "distributed"]),
    # A problem's file needs its objects' meshes (trimesh) and the constraint templates,
    # not the Sobol starts the search draws (scipy.stats), MuJoCo, plots or Dask.
    (["validate", "examples/krang_lever_50kg.yaml"],
     ["scipy.stats", "planner.search.solve", "mujoco", "matplotlib", "distributed"]),
    # A domain file needs the constraint templates, a robot or object file its own loader:
    # none the problem's meshes.
    (["validate", "domains/lever.yaml"], ["trimesh", "scipy", "planner.inputs.problem",
                                          "planner.search.solve", "mujoco"]),
    (["validate", "planner/robots/krang.yaml"], ["trimesh", "scipy", "planner.model.constraints",
                                                 "planner.inputs.problem", "mujoco"]),
    (["validate", "objects/cinder_block.yaml"], ["trimesh", "scipy", "casadi",
                                                 "planner.inputs.problem", "mujoco"]),
    # A plan file is JSON and its schema: no geometry, search or re-check.
    (["validate", "PLAN"], ["trimesh", "scipy", "casadi", "planner.search.algorithm",
                            "planner.checks.verify", "mujoco", "matplotlib"]),
    # The re-check and the executor's steps from a plan's numbers: not the search.
    (["check", "PLAN"], ["planner.search.algorithm", "planner.search.solve", "planner.api",
                         "scipy.stats", "mujoco", "matplotlib"]),
    # A picture of the plan: matplotlib and the re-check's scene, not MuJoCo or the search.
    (["show", "PLAN", "--png", "x.png"], ["planner.search.algorithm", "planner.api",
                                          "mujoco", "planner.physics.simulate"]),
])
def test_quick_commands_import_only_what_they_use(command, heavy, solved_plan, tmp_path):
    plan = tmp_path / "plan.json"
    if "PLAN" in command:
        plan.write_text(dumps(solved_plan("krang_lever_50kg")))
    argv = [str(plan) if a == "PLAN" else str(ROOT / a) if "/" in a else a for a in command]
    code, modules = _imported(argv, tmp_path)
    assert code == 0 and "click" in modules
    assert not [m for m in heavy if m in modules]


@shared("krang_lever_500kg_no_design")
def test_explaining_a_written_plan_imports_no_planner(solved_plan, tmp_path):
    """`smplan explain plan.json` reads the plan and prints its attempts: the search, the
    geometry and the solvers stay unimported, and the exit code is still the status's."""
    plan = tmp_path / "plan.json"
    plan.write_text(dumps(solved_plan("krang_lever_500kg_no_design")))
    code, modules = _imported(["explain", str(plan)], tmp_path)
    assert code == 10 and "planner.output.plan_file" in modules
    assert not [m for m in ["trimesh", "scipy", "casadi", "planner.search.algorithm",
                            "planner.inputs.problem", "planner.api"] if m in modules]


def test_explain_prints_a_table(run):
    res = run("explain", EXAMPLES / "krang_lever_500kg_no_design.yaml")
    assert res.exit_code == 10
    assert "failed action" in res.stdout and "lever_moment" in res.stdout


@shared("krang_lever_500kg_no_design")
def test_explain_reads_a_written_plan(run, solved, tmp_path):
    """A plan JSON is explained as written, not solved again: its own status's exit code and
    the table of its attempts (a solved one has nothing to explain)."""
    for name, code in (("krang_lever_500kg_no_design", 10), ("krang_lever_50kg", 0)):
        plan = solved(name).plan
        p = tmp_path / f"{name}.json"
        p.write_text(dumps(plan))
        res = run("explain", p)
        assert res.exit_code == code, res.output
        if code:
            assert "failed action" in res.stdout
            assert plan["explanation"]["attempts"][0]["failed_action"] in res.stdout
        else:
            assert "nothing to explain" in res.stdout
    assert run("explain", p, "--seed", "1").exit_code == 2      # a plan is not re-solved


def test_install_adds_only_the_package():
    """`pip install .` puts the click app inside `planner` (the console script points there)
    and no top-level module: a `cli.py` of another distribution cannot collide with it."""
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert conf["project"]["scripts"] == {"smplan": "planner.cli:command"}
    tool = conf["tool"]["setuptools"]
    assert "py-modules" not in tool
    assert all(p == "planner" or p.startswith("planner.") for p in tool["packages"])


def test_the_summary_holds_the_limit_against_the_strokes_peak(solved):
    """The line a user reads after ``smplan solve``: the lift-off force, and the stroke's
    peak (the 50 kg design's rises past twice its lift-off force) with the margin the limit
    leaves it."""
    from planner.cli import _summary
    m = solved("krang_lever_50kg").plan["mechanics"]
    line = _summary(solved("krang_lever_50kg").plan).splitlines()[-1]
    peak, fmax = m["stroke"]["peak_hand_force_N"], m["max_hand_force_N"]
    assert peak > 1.5 * m["hand_force_N"]
    assert line == (f"  hand force {m['hand_force_N']:.1f} N at lift-off, peak {peak:.1f} N "
                    f"of {fmax:.0f} N (margin {100 * (fmax - peak) / fmax:.0f} %)")


def test_a_dash_output_is_stdout_where_text_goes_there(run, tmp_path, monkeypatch):
    """``solve -o -`` is the plan on stdout (it wrote a file named ``-``); a picture's
    ``--png -`` is bad input before any work."""
    monkeypatch.chdir(tmp_path)
    res = run("solve", EXAMPLES / "bridge_gap.yaml", "-o", "-", "-q")
    assert res.exit_code == 0 and json.loads(res.stdout)["status"] == "solved"
    res = run("solve", EXAMPLES / "krang_lever_500kg_no_design.yaml", "--png", "-")
    assert res.exit_code == 31 and "--png: needs a file name" in res.stderr
    assert not (tmp_path / "-").exists()


def test_an_output_in_a_missing_folder_is_bad_input_before_any_work(run, tmp_path):
    """``-o`` (and every option naming a file to write) into a folder that does not exist:
    exit 31 with the path and the option, before the search (it used to search for its
    whole time and end in an internal error, the plan lost)."""
    missing = tmp_path / "no_such_folder"
    for args in (["solve", EXAMPLES / "krang_lever_500kg_no_design.yaml", "-o",
                  missing / "plan.json"],
                 ["solve", EXAMPLES / "krang_lever_500kg_no_design.yaml", "--png",
                  missing / "p.png"],
                 ["bench", ROOT / "benchmarks" / "suites" / "scaling.yaml", "-o",
                  missing / "results.jsonl"]):
        res = run(*args)
        assert res.exit_code == 31, res.stderr
        assert f"no folder {missing}" in res.stderr and "Traceback" not in res.stderr
        assert res.stderr.count("\n") == 1 and not missing.exists()
