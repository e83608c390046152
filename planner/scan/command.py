"""``smplan scene`` as one library call: recognise, write, validate, draw."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from ..api import load
from .cloud import ScanError, parse_pose
from .match import catalog
from .picture import draw
from .scene import Scene, SceneSettings, recognise
from .writer import Request, no_such_object, parse_assignments, problem_text

@dataclass(frozen=True)
class Result:
    scene: Scene
    text: str
    missing: tuple[str, ...]
    summary: str


def run(scans: list[Path], cameras, domain: str, goals, catalogs, density, fixed, sets,
        robot: str | None, seed: int, output: Path | None, png: Path | None,
        command: str = "") -> Result:
    poses = [parse_pose(c) for c in cameras] if cameras else [None] * len(scans)
    entries = catalog([Path(c) for c in catalogs])
    goal = parse_assignments(goals, "--goal")
    given = parse_assignments(sets, "--set")
    fixed_scan, weighed = _fixed_and_weighed(domain, goal, given, fixed)
    settings = SceneSettings(density=density, fixed=tuple(fixed_scan), weighed=tuple(weighed))
    scene = recognise(scans, poses, entries, seed, settings)
    _check_fixed(scene, fixed, given)
    name = output.stem if output else scans[0].stem
    req = Request(name, domain, robot, seed, goal, given, command)
    text, missing = problem_text(scene, req)
    if not missing:
        # The file must be one that `smplan validate` accepts: load it as the solver would.
        where = output if output else Path.cwd() / f"{name}.yaml"
        load(where, data=yaml.safe_load(text))
    if output:
        output.write_text(text)
    if png:
        draw(scene, png, np.random.default_rng(seed), f"{', '.join(s.name for s in scans)}: "
             f"{len(scene.found)} objects")
    matched = sum(1 for f in scene.found if f.match)
    summary = (f"{', '.join(str(s) for s in scans)}: {len(scene.cloud):,} points, "
               f"{len(scene.found)} objects ({matched} from the catalog: "
               + ", ".join(f"{f.name}" + (f" = {f.match.entry.name}" if f.match else "")
                           for f in scene.found)
               + f") in {scene.timings['total_s']:.2f} s")
    for w in scene.left_out:
        summary += f"\n  warning: {w}"
    if missing:
        summary += ("\n  still needs a value: " + ", ".join(missing)
                    + " (smplan validate refuses the file until then)")
    elif output:
        summary += f"\n  wrote {output} (a valid problem file)"
    return Result(scene, text, tuple(missing), summary)


def _renamed(given: dict) -> dict:
    """A new name given with ``--set NAME.name=NEW`` -> the scan's name NAME."""
    return {str(kv["name"]): scan for scan, kv in given.items()
            if isinstance(kv, dict) and "name" in kv}


def _fixed_and_weighed(domain: str, goal: dict, given: dict, fixed) -> tuple[list, list]:
    """The scan names of the objects that cannot move — ``--fixed NAME``, ``--set
    NAME.fixed=true`` and, in the lever domain, the load to overturn (the domain's load is a
    fixed object: it stays where it stands until the lever tips it) — and of those whose mass
    the user gives (``--set NAME.mass``): neither is left out for want of a density. A name may
    be the scan's (``box_1``) or the one given with ``--set box_1.name=…``."""
    renamed = _renamed(given)
    out = [renamed.get(str(n), str(n)) for n in fixed]
    out += [scan for scan, kv in given.items() if isinstance(kv, dict) and kv.get("fixed") is True]
    target = goal.get("overturn") if domain == "lever" else None
    if isinstance(target, str):
        out.append(renamed.get(target, target))
    weighed = [scan for scan, kv in given.items() if isinstance(kv, dict) and "mass" in kv]
    return out, weighed


def _check_fixed(scene: Scene, fixed, given: dict) -> None:
    names = [f.name for f in scene.found]
    renamed = _renamed(given)
    for n in fixed:
        if renamed.get(str(n), str(n)) not in names:
            raise ScanError(no_such_object(str(n), names + list(renamed), scene.left_out),
                            key="--fixed")


__all__ = ["Result", "run", "ScanError"]
