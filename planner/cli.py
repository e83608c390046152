"""smplan's command line: parses, calls the library, prints, maps statuses to exit codes.

Exit codes (DESIGN §1): 0 solved · 10 proven infeasible · 12 incomplete · 23 timeout ·
31 bad input · 35 internal error.

Each command imports what it needs inside its function, the library itself (``planner.api``:
CasADi, SciPy, trimesh) as well as the viewer, MuJoCo, the scan code and Dask: not to dodge a
cycle but so that ``smplan --help`` and the quick commands do not pay for every library's
import. At module level only click and ``core.errors`` (which imports nothing).
"""
from __future__ import annotations

import logging
import os
import sys
import time
import traceback
from pathlib import Path

import click

from . import __version__
from .core.errors import InputError

EXIT_BAD_INPUT, EXIT_INTERNAL = 31, 35
# Panels in ``smplan simulate --frames``'s strip of the MuJoCo run.
SIM_FRAMES = 8


class BadInput(click.ClickException):
    exit_code = EXIT_BAD_INPUT

    def format_message(self) -> str:
        return self.message


class _Output(click.Path):
    """A file the command writes: its folder must exist and take files, checked when the
    command line is read, before any work (``solve -o missing/plan.json`` searched for its
    whole time and then ended in an internal error, the plan lost). ``-`` is stdout where
    the command can write there (``stdout``: the value is then None, the default), else an
    error (``solve -o -`` wrote a file named ``-``)."""

    def __init__(self, stdout: bool = False):
        super().__init__(dir_okay=False)
        self.stdout = stdout

    def convert(self, value, param, ctx):
        if value == "-":
            if self.stdout:
                return None
            raise BadInput(f"-: {param.opts[-1]}: needs a file name (this one does not go "
                           "to stdout)")
        value = super().convert(value, param, ctx)
        folder = Path(os.path.abspath(value)).parent
        if not folder.is_dir():
            raise BadInput(f"{value}: {param.opts[-1]}: no folder {folder} to write it in")
        if not os.access(folder, os.W_OK):
            raise BadInput(f"{value}: {param.opts[-1]}: folder {folder} is not writable")
        return value


OUTPUT = _Output()
TEXT_OUTPUT = _Output(stdout=True)       # ``-`` (or none) is stdout


def _guard(fn):
    """Bad input -> one line and exit 31; anything unexpected -> exit 35, never a traceback
    unless --verbose."""
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except InputError as exc:
            raise BadInput(str(exc)) from None
        except (click.ClickException, click.exceptions.Exit, click.Abort):
            raise
        except Exception as exc:   # the last line of defence: report, don't dump
            if logging.getLogger().isEnabledFor(logging.DEBUG):
                traceback.print_exc()
            click.echo(f"smplan: internal error: {type(exc).__name__}: {exc} "
                       "(run with --verbose for the traceback)", err=True)
            sys.exit(EXIT_INTERNAL)
    wrapper.__name__, wrapper.__doc__ = fn.__name__, fn.__doc__
    return wrapper


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="smplan")
@click.option("-q", "--quiet", is_flag=True, help="Only errors.")
@click.option("-v", "--verbose", is_flag=True, help="Log the search as it goes.")
@click.pass_context
def main(ctx, quiet: bool, verbose: bool) -> None:
    """Design simple machines from found objects."""
    level = logging.DEBUG if verbose else (logging.ERROR if quiet else logging.WARNING)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s", force=True)
    ctx.obj = {**(ctx.obj or {}), "quiet": quiet, "verbose": verbose}


def command() -> None:
    """The ``smplan`` console script: ``main`` as this process's own command, so that
    ``--timeout`` counts from the process's start (``process_started``)."""
    main(obj={"own_process": True})


def _verbosity(fn):
    """--quiet/--verbose on a subcommand too, so `smplan solve x.yaml --quiet` works."""
    def set_quiet(ctx, _param, value):
        if value:
            ctx.ensure_object(dict)["quiet"] = True
            logging.getLogger().setLevel(logging.ERROR)

    def set_verbose(ctx, _param, value):
        if value:
            ctx.ensure_object(dict)["verbose"] = True
            logging.getLogger().setLevel(logging.DEBUG)
    fn = click.option("-q", "--quiet", is_flag=True, expose_value=False, callback=set_quiet,
                      help="Only errors.")(fn)
    return click.option("-v", "--verbose", is_flag=True, expose_value=False,
                        callback=set_verbose, help="Log the search as it goes.")(fn)


class _Progress:
    """A one-line progress display on stderr, only when stderr is a terminal."""

    def __init__(self, enabled: bool):
        self.enabled = enabled
        self.t0 = time.monotonic()
        self.shown = False

    def __call__(self, stats, node: str) -> None:
        """The search's progress (``plan_search``'s callback)."""
        self.show(f"nodes {stats.nodes_expanded}  solves {stats.solves}  "
                  f"restarts {stats.restarts}  {node[-60:]}")

    def show(self, text: str) -> None:
        if not self.enabled:
            return
        line = f"\r{time.monotonic() - self.t0:6.1f}s  {text}"
        click.echo(line[:120].ljust(120), err=True, nl=False)
        self.shown = True

    def close(self) -> None:
        if self.shown:
            click.echo("\r" + " " * 120 + "\r", err=True, nl=False)

    @classmethod
    def of(cls, ctx) -> "_Progress":
        """The command's line: on when stderr is a terminal and not ``--quiet``."""
        return cls(sys.stderr.isatty() and not ctx.obj.get("quiet"))


def process_started() -> float:
    """When this process started, on ``time.monotonic``'s clock: ``--timeout`` counts the
    whole command, imports included (Linux: /proc/self/stat; elsewhere, now)."""
    try:
        fields = Path("/proc/self/stat").read_text().rsplit(")", 1)[1].split()
        since_boot = int(fields[19]) / os.sysconf("SC_CLK_TCK")
        age = time.clock_gettime(time.CLOCK_BOOTTIME) - since_boot
    except (OSError, ValueError, IndexError, AttributeError):
        return time.monotonic()
    return time.monotonic() - max(0.0, age)


def _run(ctx, problem_path: str, seed, timeout):
    from .api import load, solve
    # In-process callers (tests, a notebook) have run long before this command: count from
    # the command, not the process, unless this process is the command.
    started = process_started() if ctx.obj.get("own_process") else time.monotonic()
    problem = load(problem_path, seed)
    progress = _Progress.of(ctx)
    try:
        return solve(problem, timeout, progress, problem_path, started)
    finally:
        progress.close()


@main.command("solve")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("-o", "--output", type=TEXT_OUTPUT,
              help="Write the plan here (default, or -: stdout).")
@click.option("--seed", type=click.IntRange(min=0), help="Override the problem's seed.")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True),
              help="Wall-clock budget for the whole run (s).")
@click.option("--png", type=OUTPUT, help="Also draw the design here.")
@click.option("--glb", type=OUTPUT,
              help="Also write the design's scene here as glTF binary.")
@_verbosity
@click.pass_context
@_guard
def solve_cmd(ctx, problem, output, seed, timeout, png, glb):
    """Plan one design; the plan JSON goes to stdout or -o."""
    from .core.status import Status
    from .output.plan_file import dumps
    outcome = _run(ctx, problem, seed, timeout)
    text = dumps(outcome.plan)
    if png and outcome.status is Status.SOLVED:
        from .output.render import render
        render(outcome.plan, Path(png))
    if glb and outcome.status is Status.SOLVED:
        _write_glb(outcome.plan, glb)
    if output:
        Path(output).write_text(text)
    else:
        click.echo(text, nl=False)
    if not ctx.obj["quiet"]:
        click.echo(_summary(outcome.plan), err=True)
    ctx.exit(outcome.exit_code)


def _summary(plan: dict) -> str:
    from .output.plan_file import force_line
    st = plan["stats"]
    head = (f"{plan['problem']['name']}: {plan['status']} in {st['time_s']:.3f} s "
            f"({st['nodes_expanded']} nodes, {st['solves']} solves, {st['restarts']} restarts)")
    if plan["status"] == "solved" and plan.get("mechanics"):
        m = plan["mechanics"]
        roles = ", ".join(f"{k} = {v}" for k, v in plan["design"]["roles"].items())
        out = f"{head}\n  {roles}\n  {force_line(m)}"
        t = (plan.get("verification") or {}).get("tolerance")
        if t and t["worst_peak_hand_force_N"] is not None:
            box = t["box"]
            fr = (f", friction {box['friction'][0]:g}-{box['friction'][1]:g}"
                  if box["friction"] else "")
            out += (f"\n  within tolerance ({box['position']:g} m, {box['yaw']:g} rad{fr}; "
                    f"{t['pose_corners']} corners): peak up to "
                    f"{t['worst_peak_hand_force_N']:.1f} N")
        return out
    if plan.get("explanation") and plan["explanation"].get("closest"):
        c = plan["explanation"]["closest"]
        return f"{head}\n  closest: {c['failed_action']}\n    {c['message']}"
    return head


@main.command("explain")
@click.argument("problem", type=click.Path(dir_okay=False))
@click.option("--seed", type=click.IntRange(min=0), help="Override the problem's seed.")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True),
              help="Wall-clock budget for the whole run (s).")
@_verbosity
@click.pass_context
@_guard
def explain_cmd(ctx, problem, seed, timeout):
    """Why there is no design: each role assignment tried and what failed. PROBLEM is a
    problem file (solved here) or a plan JSON that `smplan solve -o` wrote (read, not solved
    again: an exhausted search can take a minute)."""
    from .core.status import EXIT_CODES, Status
    if problem.endswith(".json"):
        if seed is not None or timeout is not None:
            raise click.UsageError("--seed and --timeout are for a problem file; a plan "
                                   "JSON is explained as written")
        from .output.plan_file import read_plan
        plan = read_plan(Path(problem))
    else:
        plan = _run(ctx, problem, seed, timeout).plan
    status = Status(plan["status"])
    if status is Status.SOLVED:
        click.echo(f"{plan['problem']['name']}: solved; nothing to explain.")
        click.echo(_summary(plan))
        ctx.exit(0)
    ex = plan["explanation"]
    click.echo(f"{plan['problem']['name']}: {plan['status']} — {ex['summary']}")
    rows = [("roles", "failed action", "binding constraint", "best E", "proof")]
    for a in ex["attempts"]:
        roles = ", ".join(f"{k}={v}" for k, v in a["roles"].items()) or "-"
        e = "cached" if a["skipped_by_cache"] else (
            f"{a['best_residual']:.3g}" if a["best_residual"] is not None else "-")
        proof = a["proof"]["certificate"] or f"none ({a['proof']['lm_runs']} LM runs)"
        rows.append((roles, a["failed_action"], a["message"], e, proof))
    widths = [min(max(len(r[i]) for r in rows), 110) for i in range(5)]
    for j, r in enumerate(rows):
        click.echo("  ".join(c[:110].ljust(w) for c, w in zip(r, widths)).rstrip())
        if j == 0:
            click.echo("  ".join("-" * w for w in widths))
    if ex["binding_constraints"]:
        click.echo("constraints that bound most often: " + ", ".join(
            f"{k} ({v})" for k, v in ex["binding_constraints"].items()))
    ctx.exit(EXIT_CODES[status])


@main.command("validate")
@click.argument("file", type=click.Path(dir_okay=False))
@_guard
def validate_cmd(file):
    """Check a problem, domain, object, robot or plan file."""
    if file.endswith(".json"):
        from .output.plan_file import read_plan
        read_plan(Path(file))
        kind = "plan"
    else:
        # Each kind's own loader only: a domain, object or robot file needs no problem's
        # meshes, and a robot file no constraint templates.
        from .inputs.kinds import input_kind
        kind = input_kind(Path(file))
        if kind == "problem":
            from .inputs.problem import load_problem
            from .model.constraints import TEMPLATES
            from .search.ground import check_static_args
            check_static_args(load_problem(Path(file), TEMPLATES))
        elif kind == "domain":
            from .inputs.domain import load_domain
            from .model.constraints import TEMPLATES
            load_domain(Path(file), TEMPLATES)
        elif kind == "object":
            from .inputs.objects import load_entry
            load_entry(Path(file))
        else:
            from .robots import load_robot
            load_robot(Path(file))
    click.echo(f"{file}: valid {kind} file")


@main.command("check")
@click.argument("plan", type=click.Path(dir_okay=False))
@click.pass_context
@_guard
def check_cmd(ctx, plan):
    """Re-verify a plan from its numbers alone."""
    from .checks.verify import mesh_files_exist
    from .core.status import EXIT_CODES, Status
    from .output.executor import check_plan
    from .output.plan_file import read_plan
    data = read_plan(Path(plan))
    if data["status"] != "solved":
        click.echo(f"{plan}: status {data['status']}: no design to check")
        ctx.exit(EXIT_CODES[Status(data["status"])])
    missing = mesh_files_exist(data)
    if missing:
        raise BadInput(f"{plan}: mesh file not found: {missing[0]}")
    v = check_plan(data)
    failed = [c for c in v["checks"] if not c["ok"]]
    for c in failed:
        click.echo(f"FAIL {c['name']}: {c['value']:.6g} {c['op']} {c['limit']:.6g} "
                   f"(tolerance {c['tolerance']:g})")
    n = len(v["checks"])
    if failed:
        click.echo(f"{plan}: {len(failed)} of {n} checks failed")
        ctx.exit(1)
    click.echo(f"{plan}: all {n} checks pass (min clearance "
               f"{v['min_clearance_m'] if v['min_clearance_m'] is not None else float('nan'):.4f} m)")


@main.command("show")
@click.argument("plan", type=click.Path(dir_okay=False))
@click.option("--png", type=OUTPUT, help="Write the picture here.")
@click.option("--forces", type=OUTPUT,
              help="Write the executor steps' forces against the robot's limits here.")
@click.option("--glb", type=OUTPUT,
              help="Write the scene (objects, robot links) here as glTF binary.")
@_guard
def show_cmd(plan, png, forces, glb):
    """Draw a plan: side and top views, robot, contacts and the push; or its forces; or
    export its scene as glTF."""
    from .output.render import render, render_forces
    if not png and not forces and not glb:
        raise click.UsageError("give --png, --forces and/or --glb")
    data = _solved_plan(plan, "draw")
    if png:
        click.echo(f"wrote {render(data, Path(png))}")
    if forces:
        click.echo(f"wrote {render_forces(data, Path(forces))}")
    if glb:
        click.echo(f"wrote {_write_glb(data, glb)}")


def _solved_plan(plan: str, what: str) -> dict:
    """A solved plan read from ``plan``, its mesh files present (bad input otherwise)."""
    from .checks.verify import mesh_files_exist
    from .output.plan_file import read_plan
    data = read_plan(Path(plan))
    if data["status"] != "solved":
        raise BadInput(f"{plan}: status {data['status']}: no design to {what}")
    missing = mesh_files_exist(data)
    if missing:
        raise BadInput(f"{plan}: mesh file not found: {missing[0]}")
    return data


def _write_glb(plan: dict, out: str) -> Path:
    from .viewer.glb import write_glb
    from .viewer.scene import describe
    return write_glb(describe(plan), Path(out))


@main.command("view")
@click.argument("plan", type=click.Path(dir_okay=False))
@click.option("--port", type=click.IntRange(0, 65535), default=8765, show_default=True,
              help="Serve on this port of 127.0.0.1 (0: any free port).")
@click.option("--html", type=OUTPUT,
              help="Write the viewer as one self-contained file here instead of serving it.")
@_guard
def view_cmd(plan, port, html):
    """An interactive 3-D view of a plan in the browser, offline: the design, the robot, the
    push; sliders through the lever's stroke and the executor's steps."""
    from .viewer.page import page_html
    from .viewer.scene import describe
    from .viewer.server import serve
    page = page_html(describe(_solved_plan(plan, "view")))
    if html:
        Path(html).write_text(page, encoding="utf-8")
        click.echo(f"wrote {html}")
        return
    try:
        server = serve(page, port)
    except OSError as exc:
        raise BadInput(f"--port {port}: {exc.strerror or exc}; give another (0: any free "
                       "port)") from None
    click.echo(f"smplan view: open {server.url} (Ctrl-C stops)")
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()


def _run_place(kind: str, run: dict) -> str:
    """Where a structure run's vehicle stood, in words."""
    if run["spot"] is None:
        return "on each tread" if kind == "stairs" else "on the plank's middle"
    if kind == "stairs":
        return f"at tread {run['spot']} ({run['on']}) {run['placement']}"
    return f"at the plank's {run['placement']}"


@main.command("simulate")
@click.argument("plan", type=click.Path(dir_okay=False))
@click.option("--frames", type=OUTPUT,
              help="Write side views of the planned push (a PNG strip) here.")
@click.option("--no-bisect", is_flag=True, help="Skip the search for the threshold force.")
@click.option("-o", "--output", type=OUTPUT,
              help="Also write the report as JSON here.")
@click.option("--timeout", type=click.FloatRange(min=0, min_open=True),
              help="Wall-clock budget in seconds; past it, exit 23 and no report.")
@_verbosity
@click.pass_context
@_guard
def simulate_cmd(ctx, plan, frames, no_bisect, output, timeout):
    """Run a plan in MuJoCo. A lever: does the load tip with the planned push force? Stairs,
    ramp, bridge: does the structure stand still for 2 s with a test vehicle on it? Exit 0 if
    it does, 1 if not."""
    import json
    from .core.status import EXIT_CODES, Status
    from .output.plan_file import read_plan
    from .output.render import render_sim_frames
    from .physics.simulate import Timeout, simulate, simulate_structure
    started = process_started() if ctx.obj.get("own_process") else time.monotonic()
    deadline = None if timeout is None else started + timeout
    data = read_plan(Path(plan))
    if data["status"] != "solved":
        raise BadInput(f"{plan}: status {data['status']}: no design to simulate")
    structure = bool(data.get("structure"))
    n_frames = SIM_FRAMES if frames else 0
    progress = _Progress.of(ctx)
    try:
        try:
            rep, recorded = (simulate_structure(data, n_frames, deadline=deadline,
                                                progress=progress.show) if structure
                             else simulate(data, not no_bisect, n_frames, deadline,
                                           progress.show)
                             if data.get("mechanics") else (None, None))
        finally:
            progress.close()
    except Timeout:
        click.echo(f"{plan}: the time budget (--timeout {timeout:g} s) ran out before the "
                   "simulation ended", err=True)
        ctx.exit(EXIT_CODES[Status.TIMEOUT])
    if structure:
        if frames:
            shown = rep["runs"][rep["frames_run"]]
            render_sim_frames(data, recorded, Path(frames), extra=shown["vehicle_boxes"],
                              title=f"{data['problem']['name']}: MuJoCo, {rep['duration_s']:g} s "
                                    f"with a {rep['vehicle_mass_kg'] or 0:g} kg vehicle "
                                    + _run_place(rep["kind"], shown))
    elif rep is not None:
        if frames:
            render_sim_frames(data, recorded, Path(frames))
    else:
        raise BadInput(f"{plan}: neither a lever nor a structure plan: nothing to simulate")
    if frames:
        rep["frames"] = frames
    if output:
        Path(output).write_text(json.dumps(rep, indent=2) + "\n")
    if not ctx.obj.get("quiet"):
        if structure:
            runs = rep["runs"]
            verdict = "stood still" if rep["stood"] else "did NOT stand still"
            fell = [_run_place(rep["kind"], r) for r in runs if not r["stood"]]
            click.echo(f"{plan}: the {rep['kind']} {verdict} for {rep['duration_s']:g} s in "
                       f"{rep['runs_stood']} of {len(runs)} runs with a "
                       f"{rep['vehicle_mass_kg'] or 0:g} kg test vehicle "
                       + ("at each tread's centre and corners" if rep["kind"] == "stairs"
                          else "at the plank's middle and ends")
                       + f" (most moved: {rep['worst_object']}, "
                       f"{1000 * rep['max_displacement_m']:.2f} mm, "
                       f"{rep['max_rotation_rad']:.4f} rad, "
                       f"{_run_place(rep['kind'], runs[rep['worst_run']])}; limits "
                       f"{1000 * rep['still_limits']['displacement_m']:g} mm, "
                       f"{rep['still_limits']['rotation_rad']:g} rad)")
            if fell:
                click.echo("  fell or moved with the vehicle " + "; ".join(fell))
        else:
            ok = "tipped over" if rep["tipped_with_planned_force"] else "did NOT tip"
            click.echo(f"{plan}: the load {ok} with the planned {rep['planned_force_N']:.1f} N "
                       f"(max tilt {rep['max_tilt_with_planned_force_rad']:.3f} of "
                       f"{rep['tilt_needed_rad']:.3f} rad needed"
                       + ("; the push stalled there, pressing with all of it"
                          if rep["stalled_with_planned_force"] else "") + ")")
            if "simulated_threshold_N" in rep:
                thr = rep["simulated_threshold_N"]
                shown = f"{thr:.1f} N" if thr is not None else "none up to 3x the planned force"
                err = rep.get("prediction_error")
                click.echo(f"  threshold: predicted {rep['planned_force_N']:.1f} N (peak over the "
                           f"stroke), simulated {shown}"
                           + (f", prediction {100 * err:+.1f} %" if err is not None else ""))
            click.echo(f"  with 85 % of the planned force: "
                       f"{'tipped' if rep['tipped_with_85_percent'] else 'did not tip'}")
        if frames:
            click.echo(f"wrote {frames}")
    ctx.exit(0 if (rep["stood"] if structure else rep["tipped_with_planned_force"]) else 1)


@main.command("bench")
@click.argument("suite", required=False, type=click.Path(exists=False))
@click.option("-o", "--output", type=OUTPUT, default="results.jsonl",
              show_default=True, help="JSONL results; a rerun skips the jobs it holds.")
@click.option("-j", "--jobs", "n_jobs", type=click.IntRange(min=1), default=os.cpu_count() or 1,
              show_default="the number of cores", help="Local worker processes.")
@click.option("--scheduler", metavar="ADDR", help="Run on this Dask distributed scheduler.")
@click.option("--csv", "csv_path", type=OUTPUT,
              help="CSV of all records (default: the output with .csv).")
@click.option("--plots", "plots_dir", type=click.Path(file_okay=False),
              help="Folder for the PNG plots (default: OUTPUT_plots).")
@click.option("--no-plots", is_flag=True, help="Skip the plots.")
@click.option("--compare", nargs=2, type=click.Path(exists=True, dir_okay=False),
              metavar="OLD NEW", help="Compare two results files instead of running.")
@click.pass_context
@_guard
def bench_cmd(ctx, suite, output, n_jobs, scheduler, csv_path, plots_dir, no_plots, compare):
    """Batch-run a suite file (or a folder of problems); summary, CSV and plots at the end."""
    from . import bench
    from .bench import report
    if compare:
        click.echo(report.compare(bench.latest(bench.read_records(Path(compare[0]))),
                                  bench.latest(bench.read_records(Path(compare[1])))))
        return
    if not suite:
        raise click.UsageError("give a SUITE (a suite file or a folder of problems), or --compare")
    spec = bench.load_suite(suite)
    results = bench.Results(Path(output))
    done = results.done()
    todo = [j for j in spec.jobs if j["id"] not in done]
    quiet = ctx.obj.get("quiet")
    if not quiet:
        click.echo(f"{spec.name}: {len(spec.jobs)} jobs, {len(spec.jobs) - len(todo)} already "
                   f"in {output}, running {len(todo)} "
                   f"{'on ' + scheduler if scheduler else f'in {min(n_jobs, max(1, len(todo)))} processes'}",
                   err=True)
    bar = _Bar(len(todo), sys.stderr.isatty() and not quiet)
    t0 = time.monotonic()

    def on_record(rec):
        results.add(rec)
        bar.step(rec)
    try:
        if todo:
            if scheduler:
                bench.run_dask(todo, scheduler, on_record)
            else:
                bench.run_local(todo, n_jobs, on_record)
    finally:
        bar.close()
        results.close()
    wall = time.monotonic() - t0
    ids = {j["id"] for j in spec.jobs}
    records = [r for r in bench.latest(bench.read_records(Path(output))) if r["job_id"] in ids]
    click.echo(report.summary_table(records))
    if todo and not quiet:
        click.echo(f"ran {len(todo)} jobs in {wall:.1f} s ({len(todo) / wall:.2f} jobs/s)",
                   err=True)
    csv_out = Path(csv_path) if csv_path else Path(output).with_suffix(".csv")
    report.write_csv(records, csv_out)
    written = [csv_out]
    if not no_plots:
        folder = Path(plots_dir) if plots_dir else Path(output).with_name(Path(output).stem + "_plots")
        written += report.write_plots(records, folder)
    if not quiet:
        click.echo("wrote " + ", ".join(str(p) for p in written), err=True)


class _Bar:
    """A progress bar on stderr, only on a terminal."""

    def __init__(self, total: int, enabled: bool):
        self.total, self.enabled, self.n, self.bad = total, enabled and total > 0, 0, 0
        self.t0 = time.monotonic()

    def step(self, rec: dict) -> None:
        self.n += 1
        self.bad += rec["status"] in ("crashed", "killed", "worker_killed", "error", "bad_input")
        if not self.enabled:
            return
        frac = self.n / self.total
        el = time.monotonic() - self.t0
        eta = el / frac - el if frac else 0
        bar = "#" * int(30 * frac)
        click.echo(f"\r[{bar:<30}] {self.n}/{self.total} jobs  {self.bad} failed  "
                   f"ETA {eta:5.0f} s", err=True, nl=False)

    def close(self) -> None:
        if self.enabled:
            click.echo("", err=True)


@main.command("scene")
@click.argument("scans", nargs=-1, required=True, type=click.Path(dir_okay=False))
@click.option("-o", "--output", type=TEXT_OUTPUT,
              help="Write the problem file here (default, or -: stdout).")
@click.option("--domain", type=click.Choice(["lever", "stairs", "ramp", "bridge"]),
              default="lever", show_default=True, help="The problem's domain.")
@click.option("--goal", "goals", multiple=True, metavar="KEY=VALUE",
              help="A goal key (dotted for nested: reach.at.x=2.0, reach.facing=1.57; the "
                   "value is YAML).")
@click.option("--camera", "cameras", multiple=True, metavar="POSE",
              help="Camera pose of each scan in order: x,y,z,roll,pitch,yaw or x,y,z,qw,qx,qy,qz "
                   "(default: a PCD's VIEWPOINT, else the points are in the world frame).")
@click.option("--catalog", "catalogs", multiple=True, type=click.Path(exists=False),
              help="More object entries (a file or a folder of them) to match against.")
@click.option("--density", type=click.FloatRange(min=0, min_open=True),
              help="kg/m^3 for objects no catalog entry matches (else they are left out).")
@click.option("--fixed", "fixed", multiple=True, metavar="NAME",
              help="This object cannot move (besides unknown objects of 0.15 m^3 or more).")
@click.option("--set", "sets", multiple=True, metavar="NAME.KEY=VALUE",
              help="What no scan shows: mass, lift, lift_depth, friction, fixed, or a new name.")
@click.option("--robot", help="The problem's robot (a built-in name or a path).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="Seed of the RANSAC and mesh sampling, and of the problem.")
@click.option("--png", type=OUTPUT,
              help="Also draw the points with the fitted objects here.")
@_verbosity
@click.pass_context
@_guard
def scene_cmd(ctx, scans, output, domain, goals, cameras, catalogs, density, fixed, sets, robot,
              seed, png):
    """A depth scan (point cloud or mesh, in metres; several with their camera poses) -> a
    problem file: ground plane, objects found, fitted and matched to the catalog."""
    from .scan import command
    if cameras and len(cameras) != len(scans):
        raise click.UsageError(f"give one --camera per scan ({len(scans)}), or none")
    result = command.run([Path(s) for s in scans], cameras, domain, goals, catalogs, density,
                         fixed, sets, robot, seed, Path(output) if output else None,
                         Path(png) if png else None, " ".join(["smplan", "scene", *sys.argv[2:]])
                         if sys.argv[1:2] == ["scene"] else "")
    if not output:
        click.echo(result.text, nl=False)
    if not ctx.obj.get("quiet"):
        click.echo(result.summary, err=True)


@main.command("list")
def list_cmd():
    """Built-in domains, objects and robots."""
    from .model.constraints import TEMPLATES
    from .inputs.domain import builtin_domains, load_domain
    from .inputs.objects import builtin_catalog
    from .core.resources import domains_dir, robots_dir
    from .robots import builtin_robots, load_robot
    click.echo("domains:")
    for d in builtin_domains():
        click.echo(f"  {d:18s} {load_domain(domains_dir() / f'{d}.yaml', TEMPLATES).doc}")
    click.echo("objects:")
    for name, e in builtin_catalog().items():
        click.echo(f"  {name:18s} {e.description}")
    click.echo("robots:")
    for r in builtin_robots():
        click.echo(f"  {r:18s} {load_robot(robots_dir() / f'{r}.yaml').description}")


if __name__ == "__main__":
    command()
