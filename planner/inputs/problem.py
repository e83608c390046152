"""Problem files (format 1) -> frozen dataclasses, validated once, here.

Everything downstream trusts a ``Problem``: names are unique, masses and sizes positive, every
``from:`` entry and mesh file exists, fixed objects have poses, the goal names real objects.
"""
from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import trimesh

from ..core.errors import ProblemError
from ..core.geometry import rpy_to_R
from ..core.resources import robots_dir
from ..core.status import Status
from ..core.validate import Reader, in_range
from ..core.yamlio import Marks, did_you_mean, load_yaml
from ..robots import Robot, builtin_robots, load_robot
from .catalog import Body, make_body
from .domain import Domain, load_domain, resolve_domain, builtin_domains
from .objects import SHAPE_KEYS, builtin_catalog, read_shape_fields
from .slot import Slot, make_slot
from .tolerance import Tolerance, read_tolerance


TOP_KEYS = ("smplan", "name", "description", "domain", "robot", "seed", "world", "objects",
            "goal", "expect", "solver", "tolerance")
OBJECT_KEYS = ("name", "from", "fixed", "pose", "lift", "lift_depth") + SHAPE_KEYS


@dataclass(frozen=True)
class World:
    gravity_mps2: float = 9.81
    friction: float = 0.6


@dataclass(frozen=True)
class SolverSettings:
    restarts: int = 12          # MAX_COUNT of Algorithm 1: restarts per node
    max_nodes: int = 10_000     # past this many expanded nodes the search gives up: incomplete


@dataclass(frozen=True, eq=False)
class SceneObject:
    name: str
    shape: str
    size: tuple[float, ...]
    mass_kg: float
    fixed: bool
    body: Body = field(repr=False)
    source: str | None                    # catalog entry it came from
    file: Path | None                     # mesh file
    friction: float | None
    R_WO: np.ndarray | None               # pose when fixed (or where it lies now)
    p_WO: np.ndarray | None
    lift_O: np.ndarray | None             # lever domain: where a lever tip may push up on it
    slot: Slot | None = None              # the notch under the lift point (``lift_depth``)
    class_id: int = 0                     # objects with equal shape, size and mass share one
    line: int | None = None


@dataclass(frozen=True, eq=False)
class Problem:
    name: str
    file: Path
    sha256: str
    domain: Domain
    robot: Robot | None
    seed: int
    world: World
    objects: tuple[SceneObject, ...]
    goal: dict                            # goal key -> value (object name or number)
    expect: Status | None
    solver: SolverSettings
    description: str = ""
    tolerance: Tolerance = Tolerance()    # the lever's re-check at the box's corners

    def object(self, name: str) -> SceneObject:
        return next(o for o in self.objects if o.name == name)

    @property
    def by_name(self) -> dict[str, SceneObject]:
        return {o.name: o for o in self.objects}

    @cached_property
    def tokens(self) -> dict[str, str]:
        """Each object's name-free label, its place in the canonical order: the search keys
        its nodes' seeds by these, so names never choose a restart."""
        return {o.name: f"#{i}" for i, o in enumerate(self.objects)}

    def in_order(self, names) -> list[str]:
        """``names`` (objects') in the canonical order."""
        rank = {o.name: i for i, o in enumerate(self.objects)}
        return sorted(names, key=lambda n: rank[n])


def load_problem(path: Path | str, templates: Mapping[str, Any],
                 data: dict | None = None) -> Problem:
    """Read and validate a problem file, its domain's constraint uses against ``templates``
    (see ``domain.load_domain``). With ``data``, validate that instead of the file's contents
    (a benchmark's generated or swept variant); relative paths still resolve against
    ``path``'s folder and errors name ``path``."""
    path = Path(path)
    if data is None:
        data, marks = load_yaml(path, ProblemError)
        raw = path.read_bytes()
    else:
        marks = Marks(str(path))
        raw = json.dumps(data, sort_keys=True, default=str).encode()
    r = Reader(data, (), marks, ProblemError)
    r.only(TOP_KEYS, required=("smplan", "domain", "objects", "goal"))
    if r.int("smplan") != 1:
        raise r.error(f"unsupported format {data['smplan']}; this smplan reads format 1", "smplan")
    folder = path.parent

    dname = r.str("domain")
    dpath = resolve_domain(dname, folder)
    if dpath is None:
        raise r.error(f"unknown domain '{dname}'{did_you_mean(dname, builtin_domains())}; "
                      f"built-in: {', '.join(builtin_domains())}, or give a file path", "domain")
    domain = load_domain(dpath, templates)

    robot = None
    if r.has("robot"):
        rname = r.str("robot")
        if rname in builtin_robots():
            robot = load_robot(robots_dir() / f"{rname}.yaml")
        elif (folder / rname).is_file():
            robot = load_robot(folder / rname)
        else:
            raise r.error(f"unknown robot '{rname}'{did_you_mean(rname, builtin_robots())}; "
                          f"built-in: {', '.join(builtin_robots())}, or give a file path", "robot")

    world = World()
    if r.has("world"):
        w = r.sub("world")
        w.only(("gravity", "friction"))
        world = World(w.number("gravity", 9.81, positive=True, within="gravity"),
                      w.number("friction", 0.6, nonnegative=True, within="friction"))

    solver = SolverSettings()
    if r.has("solver"):
        s = r.sub("solver")
        s.only(("restarts", "max_nodes"))
        solver = SolverSettings(s.int("restarts", solver.restarts, minimum=1, within="restarts"),
                                s.int("max_nodes", solver.max_nodes, minimum=1,
                                      within="max_nodes"))

    objects = _objects(r, folder)
    goal = _goal(r, domain, robot, {o.name for o in objects},
                 {o.name for o in objects if o.fixed})
    objects = _with_classes(objects, _goal_frame(domain, goal, objects))
    expect = None
    if r.has("expect"):
        expect = Status(r.str("expect", choices=[s.value for s in Status]))
    tolerance = Tolerance()
    if r.has("tolerance"):
        if not domain.has_template("lever_moment"):
            raise r.error(f"a tolerance box applies to lever designs (the re-check lays the "
                          f"lever down again at its corners); domain '{domain.name}' has none",
                          "tolerance")
        tolerance = read_tolerance(r.sub("tolerance"), robot.placement if robot else None)
    return Problem(r.str("name", default=path.stem), path, hashlib.sha256(raw).hexdigest(),
                   domain, robot, r.int("seed", 0, minimum=0, within="seed"), world, tuple(objects), goal,
                   expect, solver, r.str("description", default=""), tolerance)


def _objects(r: Reader, folder: Path) -> list[SceneObject]:
    catalog = builtin_catalog()
    out: list[SceneObject] = []
    names: dict[str, int] = {}
    items = r.items("objects")
    if not items:
        raise r.error("needs at least one object", "objects")
    for o in items:
        o.only(OBJECT_KEYS, required=("name",))
        name = o.str("name")
        if name in names:
            raise o.error(f"duplicate object name '{name}' (first on line {names[name]})", "name")
        names[name] = o.marks.line(o.path + ("name",))
        fields: dict = {}
        source = None
        if o.has("from"):
            source = o.str("from")
            if source not in catalog:
                raise o.error(f"unknown catalog object '{source}'{did_you_mean(source, catalog)}; "
                              f"the catalog has {', '.join(catalog)}", "from")
            fields.update(catalog[source].fields)
        own = read_shape_fields(o, folder)
        if "shape" in own and source and own["shape"] != fields.get("shape"):
            fields.pop("size", None)
            fields.pop("file", None)
        if "mass" in own:
            fields.pop("density", None)
        if "density" in own:
            fields.pop("mass", None)
        fields.update(own)
        if "shape" not in fields:
            raise o.error("needs 'shape' (box, prism, cylinder, mesh) or 'from' a catalog entry")
        shape = fields["shape"]
        file_mesh = None
        if shape == "mesh":
            if "file" not in fields:
                raise o.error("a mesh object needs 'file'")
            file_mesh = _load_mesh(fields["file"], o)
        elif "size" not in fields:
            raise o.error(f"a {shape} needs 'size'")
        else:
            want = 2 if shape == "cylinder" else 3
            if len(fields["size"]) != want:
                raise o.error(f"a {shape} takes {want} sizes, got {len(fields['size'])}", "size")
        size = fields.get("size") or tuple(float(x) for x in file_mesh.extents)
        if file_mesh is not None and "size" not in fields:
            for x in size:
                in_range(x, "size", lambda m: o.error(f"the mesh's extent {m}", "file"))
        if "mass" not in fields and "density" not in fields:
            raise o.error("needs 'mass' or 'density'")
        body = make_body(shape, size, 1.0, fields.get("com"), file_mesh)
        mass = fields["mass"] if "mass" in fields else fields["density"] * float(body.mesh.volume)
        body = make_body(shape, size, mass, fields.get("com"), file_mesh)
        fixed = o.bool("fixed", False)
        R = p = None
        if o.has("pose"):
            pr = o.sub("pose")
            pr.only(("xyz", "rpy"), required=("xyz",))
            p = np.array(pr.vector("xyz", 3, within="position"))
            R = rpy_to_R(pr.vector("rpy", 3, within="angle")) if pr.has("rpy") else np.eye(3)
        elif fixed:
            raise o.error(f"fixed object '{name}' needs a pose: {{xyz: [x, y, z], rpy: [r, p, y]}}")
        lift = None
        if o.has("lift"):
            lift = np.array(o.vector("lift", 3))
            half = body.extents_m / 2 + 1e-9
            if np.any(np.abs(lift) > half):
                raise o.error(f"lift point {[float(v) for v in lift]} lies outside the object's extents "
                              f"±{[round(float(h), 4) for h in half]}", "lift")
        slot = None
        if o.has("lift_depth"):
            if lift is None:
                raise o.error("'lift_depth' needs a 'lift' point", "lift_depth")
            if shape != "box":
                raise o.error(f"a slot ('lift_depth') needs a box load, not a {shape}",
                              "lift_depth")
            try:
                slot = make_slot(size, lift, o.number("lift_depth", nonnegative=True))
            except ValueError as exc:
                raise o.error(str(exc), "lift_depth") from None
        out.append(SceneObject(name, shape, tuple(size), float(mass), fixed, body, source,
                               fields.get("file"), fields.get("friction"), R, p, lift,
                               slot, line=o.marks.line(o.path)))
    return out


def _goal_frame(domain: Domain, goal: dict, objects: list[SceneObject]
                ) -> tuple[np.ndarray, np.ndarray]:
    """The goal's own frame (origin, rotation about z): the first of the goal's anchors the
    domain lists — an object it names (the lever's load: its position and its x axis's yaw),
    a reach (its point and facing) or a span (from its first object towards the second) —
    else the world's. Poses seen from it are the same however the whole scene is moved or
    turned, and for an anchor square to the world they order as the world's do."""
    by_name = {o.name: o for o in objects}
    for k, spec in domain.goal_keys.items():
        if k not in goal:
            continue
        if spec.kind == "object" and by_name[goal[k]].p_WO is not None:
            o = by_name[goal[k]]
            R = o.R_WO
            j = 0 if abs(R[2, 0]) < 1 - 1e-9 else 1          # a horizontal body axis
            return np.asarray(o.p_WO, float), _Rz(float(np.arctan2(R[1, j], R[0, j])))
        if spec.kind == "reach":
            at = goal[k]["at"]
            return (np.array([at["x"], at.get("y", 0.0), 0.0]),
                    _Rz(float(goal[k].get("facing", 0.0))))
        if spec.kind == "span":
            a, b = (np.asarray(by_name[goal[k][e]].p_WO, float) for e in ("from", "to"))
            return a, _Rz(float(np.arctan2(b[1] - a[1], b[0] - a[0])))
    return np.zeros(3), np.eye(3)


def _Rz(yaw: float) -> np.ndarray:
    if yaw == 0.0:
        return np.eye(3)
    c, s = np.cos(yaw), np.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _with_classes(objs: list[SceneObject], frame: tuple[np.ndarray, np.ndarray]
                  ) -> list[SceneObject]:
    """The objects in a canonical order, each with its class: names, the file's order and
    where the whole scene stands are not the problem, so none may change a design. The
    search meets objects in this order, and its restarts' seeds name them by their place in
    it (``Problem.tokens``), so a renamed, reordered, moved or turned problem is searched as
    written: within a class by pose seen from the goal's frame (``_goal_frame``; before,
    the world's: the 100 kg example moved and turned 2.3 rad took the other cinder block as
    its fulcrum). Objects that tie on everything but their names are identical, and which
    of them comes first does not matter."""
    origin, R_G = frame

    def r9(v) -> tuple:
        return () if v is None else tuple(float(x) for x in np.round(np.ravel(v), 9))

    def kind(o: SceneObject) -> tuple:          # what a class of interchangeable objects shares
        return (o.shape, r9(o.size), round(o.mass_kg, 9), o.fixed, r9(o.body.com_O),
                str(o.file), -1.0 if o.friction is None else o.friction)

    def where(o: SceneObject) -> tuple:
        s = o.slot
        p = None if o.p_WO is None else R_G.T @ (np.asarray(o.p_WO, float) - origin)
        R = None if o.R_WO is None else R_G.T @ o.R_WO
        return (r9(p), r9(R), r9(o.lift_O),
                () if s is None else (s.axis, s.sign, round(s.depth_m, 9)))

    objs = sorted(objs, key=lambda o: (kind(o), where(o), o.name))
    keys: dict[tuple, int] = {}
    out = []
    for i, o in enumerate(objs):
        cid = keys.setdefault(kind(o), i)
        out.append(SceneObject(**{**o.__dict__, "class_id": cid}))
    return out


def _load_mesh(path: Path, o: Reader) -> trimesh.Trimesh:
    try:
        mesh = trimesh.load(str(path), force="mesh")
    except Exception as exc:   # trimesh raises many types for unreadable files
        raise o.error(f"cannot read mesh {path.name}: {exc}", "file") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise o.error(f"mesh {path.name} has no triangles", "file")
    if not mesh.is_watertight:
        raise o.error(f"mesh {path.name} is not watertight (its volume and mass are undefined)",
                      "file")
    return mesh


def _goal(r: Reader, domain: Domain, robot: Robot | None, names: set[str],
          fixed: set[str]) -> dict:
    g = r.sub("goal")
    g.only(tuple(domain.goal_keys), required=[k for k, v in domain.goal_keys.items() if v.required])
    out: dict = {}
    for k, spec in domain.goal_keys.items():
        if k in g.data:
            if spec.kind == "object":
                v = g.str(k)
                if v not in names:
                    raise g.error(f"no object named '{v}'{did_you_mean(v, names)}", k)
                out[k] = v
            elif spec.kind == "number":
                out[k] = g.number(k, positive=True, within="goal")
            elif spec.kind == "reach":
                out[k] = _reach(g.sub(k))
            elif spec.kind == "span":
                t = g.sub(k)
                t.only(("from", "to"), required=("from", "to"))
                for end in ("from", "to"):
                    v = t.str(end)
                    if v not in fixed:
                        raise t.error(f"no fixed object named '{v}'{did_you_mean(v, fixed)}"
                                      f" (a span runs between two fixed objects)", end)
                if t.data["from"] == t.data["to"]:
                    raise t.error("a span runs between two different objects", "to")
                out[k] = {"from": t.data["from"], "to": t.data["to"]}
            else:
                out[k] = g.raw(k)
        elif isinstance(spec.default, float):
            out[k] = spec.default
        elif spec.default:
            head, _, key = spec.default.partition(".")
            if head == "robot":
                if robot is None:
                    raise g.error(f"give '{k}' or a robot to take it from")
                out[k] = {"max_hand_force": robot.max_hand_force_N}[key]
    return out


def _reach(t: Reader) -> dict:
    """A goal's ``reach``: ``{height, at: {x, y}, facing}``. The wall plane (a ramp's target
    edge) passes through at's point (y default 0) normal to the climb's direction, the yaw
    ``facing`` (rad, default 0: the climb runs along +x and the plane is x = at.x). Keys not
    written are left out, so a plan echoes the goal as it was given."""
    t.only(("height", "at", "facing"), required=("height", "at"))
    at = t.sub("at")
    at.only(("x", "y"), required=("x",))
    out = {"height": t.number("height", positive=True, within="length"),
           "at": {"x": at.number("x", within="position")}}
    if at.has("y"):
        out["at"]["y"] = at.number("y", within="position")
    if t.has("facing"):
        out["facing"] = t.number("facing", within="angle")
    return out
