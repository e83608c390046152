"""A recognised scene -> the text of a format-1 problem file, with a comment per object on how
it was recognised and how well it fits, and a list of the keys that still need a value.

What no scan shows comes from the command line (``--goal``, ``--set NAME.KEY=VALUE``,
``--density``) or is left for the user: a fixed object's mass, the load's lift point and slot.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import yaml

from ..core.resources import domains_dir
from ..core.yamlio import did_you_mean
from ..inputs.domain import load_domain
from ..model.constraints import TEMPLATES
from .cloud import ScanError
from .scene import Found, Scene

SNAP_M = 0.01           # a lift point this close to a fitted side face is put on it
SET_KEYS = ("name", "mass", "fixed", "lift", "lift_depth", "friction")


@lru_cache(maxsize=None)
def required_goal(domain: str) -> tuple[str, ...]:
    """The goal keys a built-in domain requires (its file's ``required: true``), in its order."""
    path = domains_dir() / f"{domain}.yaml"
    if not path.is_file():
        return ()
    return tuple(k for k, v in load_domain(path, TEMPLATES).goal_keys.items() if v.required)


@dataclass(frozen=True)
class Request:
    name: str
    domain: str
    robot: str | None = None
    seed: int = 0
    goal: dict = field(default_factory=dict)
    sets: dict = field(default_factory=dict)        # object name -> {key: value}
    command: str = ""


def parse_assignments(items, what: str) -> dict:
    """``KEY=VALUE`` strings (KEY may be dotted: ``reach.at.x=2``; VALUE is YAML) -> a nested
    dict."""
    out: dict = {}
    for item in items:
        key, eq, raw = item.partition("=")
        if not eq or not key.strip():
            raise ScanError(f"'{item}': expected KEY=VALUE", key=what)
        try:
            value = yaml.safe_load(raw)
        except yaml.YAMLError as exc:
            raise ScanError(f"'{item}': the value is not YAML ({exc.problem})", key=what) from None
        node = out
        parts = key.strip().split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ScanError(f"'{item}': '{p}' already has a value", key=what)
        if isinstance(value, dict) and isinstance(node.get(parts[-1]), dict):
            node[parts[-1]].update(value)
        else:
            node[parts[-1]] = value
    return out


def problem_text(scene: Scene, req: Request) -> tuple[str, list[str]]:
    """The file's text and the keys that still need a value (``object.key`` or ``goal.key``)."""
    by_name = {f.name: f for f in scene.found}
    sets = {}
    for name, kv in req.sets.items():
        if name not in by_name:
            raise ScanError(f"no object named '{name}' in the scene{did_you_mean(name, by_name)};"
                            f" it has {', '.join(by_name) or 'none'}", key="--set")
        if not isinstance(kv, dict):
            raise ScanError(f"'{name}': expected NAME.KEY=VALUE", key="--set")
        for k in kv:
            if k not in SET_KEYS:
                raise ScanError(f"'{name}.{k}': can set only {', '.join(SET_KEYS)}"
                                f"{did_you_mean(k, SET_KEYS)}", key="--set")
        sets[name] = kv
    names = {f.name: str(sets.get(f.name, {}).get("name", f.name)) for f in scene.found}
    goal = dict(req.goal)
    notes = []
    fixed_now = [f for f in scene.found if sets.get(f.name, {}).get("fixed", f.fixed)]
    if req.domain == "lever" and "overturn" not in goal and len(fixed_now) == 1:
        goal["overturn"] = names[fixed_now[0].name]
        notes.append(f"overturn: {goal['overturn']} is the one fixed object")
    elif req.domain == "lever" and "overturn" in goal:
        goal["overturn"] = _load_to_overturn(goal["overturn"], names, sets, scene.left_out)
        notes.append(f"overturn: {goal['overturn']} is fixed (the lever domain's load stands "
                     "where it is until the lever tips it)")
    missing = [f"goal.{k}" for k in required_goal(req.domain) if k not in goal]
    lines = _header(scene, req) + [
        "smplan: 1", f"name: {req.name}", f"domain: {req.domain}"]
    if req.robot:
        lines.append(f"robot: {req.robot}")
    lines += [f"seed: {req.seed}", "world: {gravity: 9.81, friction: 0.6}", "objects:"]
    target = goal.get("overturn") if req.domain == "lever" else None
    for f in scene.found:
        kv = sets.get(f.name, {})
        entry, need = _object(f, names[f.name], kv, target)
        missing += need
        lines += [f"  # {c}" for c in _comments(f, _is_fixed(f, names[f.name], kv, target))]
        lines.append(f"  - {entry}")
    for w in scene.left_out:
        lines.append(f"  # {w}")
    lines.append("goal:" if goal else "goal: {}")
    lines += [f"  {k}: {_flow(v)}" for k, v in goal.items()]
    lines += [f"# {n}" for n in notes]
    if missing:
        lines.append("# Still needs a value (smplan validate refuses the file until then):")
        lines += [f"#   {m}: {_HINTS.get(m.split('.')[-1], '')}" for m in missing]
    return "\n".join(lines) + "\n", missing


_HINTS = {"mass": "kg (--set NAME.mass=KG, or --density for every unknown object)",
          "lift": "where a lever tip may lift it, in its own frame: [x, y, z] on a side face "
                  "(--set NAME.lift=[x,y,z]; add NAME.lift_depth for a slot)",
          "overturn": "the object to overturn (--goal overturn=NAME)",
          "reach": "{height: H, at: {x: X}} (--goal reach.height=H --goal reach.at.x=X)",
          "span": "{from: NAME, to: NAME} (--goal span.from=A --goal span.to=B)",
          "max_rise": "m between successive step tops (--goal max_rise=0.3)"}


def _header(scene: Scene, req: Request) -> list[str]:
    g, c = scene.ground, scene.cloud
    matched = sum(1 for f in scene.found if f.match)
    out = [f"# Made by smplan scene from {', '.join(_base(p) for p in c.files)} "
           f"({len(c.files)} scan{'s' if len(c.files) > 1 else ''}, {len(c):,} points).",
           f"# Ground: RANSAC plane of {g.inliers:,} points, RMS {1e3 * g.rms_m:.1f} mm, levelled "
           f"by {np.degrees(g.tilt_rad):.2f}°"
           + (f"; depth noise {1e3 * g.sigma_per_m2:.2f} mm at 1 m, growing with range²."
              if g.sigma_per_m2 else "."),
           f"# {len(scene.found)} objects: {matched} matched to the catalog, "
           f"{len(scene.found) - matched} fitted. A size marked + is only a lower bound."]
    if req.command:
        out.append(f"# {req.command}")
    return out


def _base(p: str) -> str:
    return p.replace("\\", "/").rsplit("/", 1)[-1]


def _is_fixed(f: Found, name: str, kv: dict, target: str | None) -> bool:
    """As recognised or as ``--set NAME.fixed`` says; the lever's load to overturn always."""
    return bool(kv.get("fixed", f.fixed)) or (target is not None and target == name)


def _comments(f: Found, fixed: bool) -> list[str]:
    fit = f.fit
    dims = " x ".join(f"{v:.3f}{'+' if lb else ''}" for v, lb in zip(fit.size, fit.lower_bound))
    alt = ", ".join(f"{k} {1e3 * v:.1f} mm" for k, v in fit.alternatives.items())
    how = (f"{fit.shape} {dims} m fitted to {fit.n_points:,} points: RMS {1e3 * fit.rms_m:.1f} mm"
           f" to its surface{f' (tried: {alt})' if alt else ''}; faces seen "
           f"{' '.join(fit.seen) or 'none'}")
    if f.match:
        m = f.match
        src = "built-in" if m.entry.builtin else m.entry.file.name
        what = (f"matched {m.entry.name} ({src}): largest size difference "
                f"{1e3 * m.error_m:.0f} mm"
                + (f"; completed from the catalog along {', '.join(m.completed)}"
                   if m.completed else "")
                + (f"; next best {m.runner_up[0]} ({1e3 * m.runner_up[1]:.0f} mm)"
                   if m.runner_up else ""))
    else:
        why = ("movable" if not fixed else "fixed: too big to move" if f.fixed_by_size else
               "fixed: as given (--fixed, --set NAME.fixed or the load to overturn)")
        what = f"no catalog entry within tolerance: the fitted shape, {why}"
        if any(fit.lower_bound):
            what += "; sizes marked + were not fully seen"
    return [how, what]


def no_such_object(name: str, names, left_out) -> str:
    """'no object named NAME in the scene (did you mean …?); it has …', naming the objects
    left out too (their names were counted: ``--set`` can give one a mass)."""
    gone = [w.split(" (", 1)[0] for w in left_out]
    if name in gone:
        return (f"'{name}' was left out of the scene: it matches no catalog entry and has no "
                f"mass (give --density, or --set {name}.mass=KG)")
    return (f"no object named '{name}' in the scene{did_you_mean(name, sorted(names) + gone)}; "
            f"it has {', '.join(sorted(names)) or 'none'}"
            + (f" (left out: {', '.join(gone)})" if gone else ""))


def _load_to_overturn(target, names: dict, sets: dict, left_out) -> str:
    """The lever's ``--goal overturn=NAME``: an object of the file, by its written name or its
    scan name (``box_1`` renamed with ``--set box_1.name=…``), which must be fixed."""
    written = set(names.values())
    if not isinstance(target, str):
        raise ScanError(f"'overturn={target}': expected an object's name", key="--goal")
    if target not in written:
        if target in names:
            target = names[target]
        else:
            raise ScanError(f"'overturn={target}': {no_such_object(target, written, left_out)}",
                            key="--goal")
    scan = next(k for k, v in names.items() if v == target)
    if sets.get(scan, {}).get("fixed", True) is not True:
        raise ScanError(f"'overturn={target}' with --set {scan}.fixed=false: the lever "
                        "domain's load is a fixed object (it stands until the lever tips it)",
                        key="--goal")
    return target


def _object(f: Found, name: str, kv: dict, target: str | None) -> tuple[str, list[str]]:
    fixed = _is_fixed(f, name, kv, target)
    d: dict = {"name": name}
    m = f.match
    if m and m.entry.builtin:
        d["from"] = m.entry.name
        if m.entry.stock:
            d["size"] = _round(m.size)
    else:
        d["shape"] = f.shape
        d["size"] = _round(f.size)
    mass = kv.get("mass", f.mass_kg if not (m and m.entry.builtin) else None)
    if m and not m.entry.builtin and "mass" not in kv:
        if m.entry.mass_kg is not None:
            mass = m.entry.mass_kg
        else:
            d["density"] = m.entry.density
            mass = None
    if mass is not None:
        d["mass"] = round(float(mass), 3)
    if "friction" in kv:
        d["friction"] = kv["friction"]
    if fixed:
        d["fixed"] = True
    d["pose"] = {"xyz": _round(f.p_GO), "rpy": [round(float(a), 6) + 0.0 for a in f.rpy]}
    if "lift" in kv:
        d["lift"] = _on_face(kv["lift"], f, name)
    if "lift_depth" in kv:
        d["lift_depth"] = kv["lift_depth"]
    need = []
    if "mass" not in d and "density" not in d and "from" not in d:
        need.append(f"{name}.mass")
    if target == name and "lift" not in d:
        need.append(f"{name}.lift")
    return _flow(d), need


def _on_face(lift, f: Found, name: str):
    """A lift point given on a side face of the real load (its frame: x towards the world's x)
    lies on the fitted face only within the fit's error: put it on the face when it is within
    ``SNAP_M`` of it, so the slot under it starts at the face. The face is the one of the size
    as written (rounded to 0.1 mm), its half kept to 0.05 mm, so that the point is on it and
    not a rounding step outside the object."""
    if not (isinstance(lift, list) and len(lift) == 3
            and all(isinstance(v, (int, float)) for v in lift)) or f.shape != "box":
        return lift          # the problem loader says what is wrong with it
    half = np.array(_round(f.size)) / 2
    p = np.array(lift, float)
    k = int(np.argmin([abs(half[i] - abs(p[i])) for i in (0, 1)]))
    if 0 < abs(half[k] - abs(p[k])) <= SNAP_M:
        p[k] = np.copysign(half[k], p[k])
    return [round(float(v), 5) + 0.0 for v in p]


def _round(v) -> list[float]:
    return [round(float(x), 4) + 0.0 for x in v]


def _flow(v) -> str:
    """YAML flow style, short: {a: 1, b: [1, 2]}."""
    if isinstance(v, dict):
        return "{" + ", ".join(f"{k}: {_flow(x)}" for k, x in v.items()) + "}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_flow(x) for x in v) + "]"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        # Fixed notation: PyYAML (YAML 1.1) reads "9e-05" as a string, not a number.
        if abs(v) < 5e-7:
            return "0.0"
        t = f"{v:.6f}".rstrip("0")
        return t + "0" if t.endswith(".") else t
    if isinstance(v, (int, str)) or v is None:
        return yaml.safe_dump(v, default_flow_style=True).strip().removesuffix("...").strip()
    return str(v)
