"""Domain files -> action schemas (STRIPS: params, pre, add, del) with the discrete choices each
action branches on and the constraint templates it adds; grounding over objects and classes.

Syntax (documented in the README): variables are written ``$name``; ``params`` bind objects by
type, ``pre`` literals may bind further variables by matching the state, ``choose`` branches on
features (``faces($f)``, ``top_edges($f, $base)``, ``turns($b, $base)``); ``place`` puts an
object ``free``, ``on_ground`` or ``on`` another's top, optionally at a fixed quarter ``turn``
(which keeps its pose affine: the LP path); constraint arguments are variables,
constants (``load``), feature pairs (``[$l, $bottom]``), feature functions (``lift_point(load)``,
``opposite($l, $bottom)``), references (``goal.max_hand_force``, ``world.friction``) or numbers.
"""
from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..core.errors import DomainError
from ..core.resources import builtin_names, domains_dir
from ..core.validate import Reader, type_name
from ..core.yamlio import did_you_mean, load_yaml

# --- what a name in a domain file may refer to --------------------------------------------

# Object types a parameter may ask for; each is a test on an object of the problem.
TYPES = {
    "any": lambda o: True,
    "movable": lambda o: not o.fixed,
    "fixed": lambda o: o.fixed,
    # A plank: a movable box whose longest side is at least four times its second.
    "plank": lambda o: not o.fixed and o.shape == "box" and _elongation(o) >= 4.0,
    "block": lambda o: not o.fixed and o.shape != "cylinder" and _elongation(o) < 4.0,
    # A box to build with (stairs, a bridge's raise): a movable box that is not a plank.
    "box": lambda o: not o.fixed and o.shape == "box" and _elongation(o) < 4.0,
}

# Choice generators: name -> (argument kinds, kind of the values, the object they belong to).
CHOICES = {
    "faces": (("object",), "face"),
    "top_edges": (("object", "face"), "edge"),
    "long_faces": (("object",), "face"),
    "end_faces": (("object",), "face"),
    # Base faces ordered by the height they give, tallest first (stairs reach up sooner).
    "bases": (("object",), "face"),
    # Quarter turns about the vertical that give a distinct footprint: "0", "90".
    "turns": (("object", "face"), "turn"),
}

# Feature functions usable inside constraint arguments: name -> (argument kinds, result kind).
FUNCTIONS = {
    "opposite": (("object", "face"), "face"),
    "lift_point": (("object",), "point"),
    "lift_face": (("object",), "face"),
    "hand": (("object",), "point"),
}

# How a place entry may put an object: on the ground on a base face, on top of another
# object (``on``), or free. ``turn`` (a ``turns(...)`` choice) fixes the yaw to a quarter
# turn, which keeps every coordinate of the pose affine in the variables (the LP path).
# ``across`` rests a plank across another object's edge with its other face through a point
# (a lever under a lift point): ``{across: [$f, $edge], bottom: $b, tip: $t, at: POINT,
# facing: FACE}`` (``Model.place_across``).
PLACEMENTS = ("on_ground", "on", "across", "free")
REFS = {"goal", "world", "robot"}


def _elongation(o) -> float:
    e = sorted(o.body.extents_m, reverse=True)
    return float(e[0] / max(e[1], 1e-12))


# --- the parsed domain --------------------------------------------------------------------

@dataclass(frozen=True)
class Expr:
    """A parsed argument: kind is var | const | num | ref | call | feature."""
    kind: str
    value: Any
    args: tuple["Expr", ...] = ()

    def __str__(self) -> str:
        if self.kind == "var":
            return f"${self.value}"
        if self.kind == "call":
            return f"{self.value}({', '.join(map(str, self.args))})"
        if self.kind == "feature":
            return f"[{self.args[0]}, {self.args[1]}]"
        return str(self.value)


@dataclass(frozen=True)
class ConstraintUse:
    template: str
    args: dict[str, Expr]
    line: int | None


@dataclass(frozen=True)
class Place:
    """Where an action puts an object: ``on_ground`` on face ``base``, ``on`` the top face of
    ``support`` on face ``base``, or ``free``; ``turn`` names the quarter-turn choice when the
    yaw is fixed (None: the yaw is a variable)."""
    kind: str
    base: str | None = None           # variable names
    support: Expr | None = None
    turn: str | None = None
    across: dict[str, Expr] | None = None   # ``across``: edge, bottom, tip, at, facing


@dataclass(frozen=True)
class Action:
    name: str
    params: dict[str, str]                 # $var -> type
    pre: tuple[tuple[Expr, ...], ...]
    add: tuple[tuple[Expr, ...], ...]
    delete: tuple[tuple[Expr, ...], ...]
    choose: dict[str, Expr]                # $var -> generator call
    place: dict[str, Place]                # $var -> where the action puts it
    constraints: tuple[ConstraintUse, ...]
    var_kinds: dict[str, tuple[str, str | None]]   # $var -> (object|face|edge, owner $var)


# What a goal key holds: an object name, a positive number, a free mapping, a target
# ``{height, at: {x}}`` (stairs, ramp) or a ``{from: NAME, to: NAME}`` span (bridge).
GOAL_KINDS = ("object", "number", "mapping", "reach", "span")


@dataclass(frozen=True)
class GoalKey:
    name: str
    kind: str                    # one of GOAL_KINDS
    required: bool
    default: str | float | None  # a number or a reference such as robot.max_hand_force


@dataclass(frozen=True)
class Domain:
    name: str
    doc: str
    file: Path
    goal_keys: dict[str, GoalKey]
    constants: dict[str, str]              # name -> goal key naming an object ("span.from")
    init: tuple[tuple[Expr, ...], ...]     # facts true at the start, besides free/fixed
    goal: tuple[tuple[Expr, ...], ...]
    actions: tuple[Action, ...]

    def has_template(self, template: str) -> bool:
        """Whether some action of the domain uses constraint ``template``."""
        return any(u.template == template for a in self.actions for u in a.constraints)


_CALL = re.compile(r"^([A-Za-z_]\w*)\((.*)\)$")
_NAME = re.compile(r"^\$?[A-Za-z_]\w*$")


def builtin_domains() -> list[str]:
    return builtin_names(domains_dir())


def resolve_domain(name: str, relative_to: Path) -> Path | None:
    if name in builtin_domains():
        return domains_dir() / f"{name}.yaml"
    path = Path(name) if Path(name).is_absolute() else relative_to / name
    return path if path.is_file() else None


def load_domain(path: Path, templates: Mapping[str, Any]) -> Domain:
    """Read and check a domain file. ``templates`` maps the constraint template names a
    domain may use to their classes (``constraints.TEMPLATES``, their ``ARGS`` and
    ``optional``): the registry is code of the model, above this reader, so its caller hands
    it over and each use's name and arguments are checked here, with the file's lines."""
    data, marks = load_yaml(path, DomainError)
    r = Reader(data, (), marks, DomainError)
    r.only(("smplan_domain", "name", "doc", "goal_keys", "constants", "init", "goal", "actions"),
           required=("smplan_domain", "goal", "actions"))
    if r.int("smplan_domain") != 1:
        raise r.error("unsupported domain format; this smplan reads format 1", "smplan_domain")
    goal_keys = {}
    if r.has("goal_keys"):
        gk = r.sub("goal_keys")
        for k in gk.data:
            g = gk.sub(k)
            g.only(("kind", "required", "default"), required=("kind",))
            kind = g.str("kind", choices=GOAL_KINDS)
            default = None
            if g.has("default"):
                default = (g.number("default") if kind == "number"
                           and not isinstance(g.raw("default"), str) else g.str("default"))
            goal_keys[k] = GoalKey(k, kind, g.bool("required", False), default)
    constants = {}
    if r.has("constants"):
        cr = r.sub("constants")
        for k, v in cr.data.items():
            key, _, part = str(v)[5:].partition(".")
            spec = goal_keys.get(key)
            ok = isinstance(v, str) and v.startswith("goal.") and spec is not None and (
                (spec.kind == "object" and not part) or (spec.kind == "span"
                                                          and part in ("from", "to")))
            if not ok:
                raise cr.error(f"a constant is bound to 'goal.KEY' for an object goal key or "
                               f"'goal.KEY.from'/'.to' for a span; got "
                               f"{v!r}{did_you_mean(key, goal_keys)}", k)
            constants[k] = v[5:]
    scope_consts = set(constants)
    goal = tuple(_literal(x, r, ("goal", i), scope_consts, {}) for i, x in
                 enumerate(_list(r, "goal")))
    init = tuple(_literal(x, r, ("init", i), scope_consts, {}) for i, x in
                 enumerate(_list(r, "init")))
    actions = []
    seen = set()
    for ar in r.items("actions"):
        a = _action(ar, scope_consts, templates)
        if a.name in seen:
            raise ar.error(f"duplicate action name '{a.name}'", "name")
        seen.add(a.name)
        actions.append(a)
    _infer_kinds(actions, r)
    return Domain(r.str("name", default=path.stem), r.str("doc", default=""), path, goal_keys,
                  constants, init, goal, tuple(actions))


def _list(r: Reader, key: str) -> list:
    v = r.raw(key, [])
    if not isinstance(v, list):
        raise r.error(f"expected a list, got {type_name(v)}", key)
    return v


def parse_expr(text: Any, err) -> Expr:
    if isinstance(text, bool):
        raise err(f"expected an argument, got {text!r}")
    if isinstance(text, (int, float)):
        return Expr("num", float(text))
    if isinstance(text, list):
        if len(text) != 2:
            raise err(f"a feature is written [object, feature], got {text!r}")
        return Expr("feature", None, (parse_expr(text[0], err), parse_expr(text[1], err)))
    if not isinstance(text, str):
        raise err(f"expected an argument, got {type_name(text)}")
    s = text.strip()
    m = _CALL.match(s)
    if m:
        inner = [a.strip() for a in m.group(2).split(",") if a.strip()]
        return Expr("call", m.group(1), tuple(parse_expr(a, err) for a in inner))
    if "." in s:
        head, _, key = s.partition(".")
        if head not in REFS:
            raise err(f"unknown reference '{s}'; references start with goal., world. or robot.")
        return Expr("ref", (head, key))
    if not _NAME.match(s):
        raise err(f"cannot read argument '{s}'")
    return Expr("var", s[1:]) if s.startswith("$") else Expr("const", s)


def _literal(x: Any, r: Reader, path, consts, bound: dict | None) -> tuple[Expr, ...]:
    err = lambda m: r.marks.error(path, m, DomainError)  # noqa: E731
    if not isinstance(x, list) or not x or not isinstance(x[0], str):
        raise err(f"a literal is a list [predicate, args...], got {x!r}")
    out = [Expr("const", x[0])]
    for a in x[1:]:
        e = parse_expr(a, err)
        if e.kind not in ("var", "const"):
            raise err(f"literal arguments are variables or constants, got '{a}'")
        if e.kind == "const" and e.value not in consts:
            raise err(f"unknown constant '{e.value}'{did_you_mean(e.value, consts)}")
        if e.kind == "var" and bound is not None and e.value not in bound:
            raise err(f"variable '${e.value}' is not bound here (bind it in params, pre or choose)")
        out.append(e)
    return tuple(out)


def _action(ar: Reader, consts: set, templates: dict) -> Action:
    ar.only(("name", "doc", "params", "pre", "add", "del", "choose", "place", "constraints"),
            required=("name",))
    name = ar.str("name")
    params: dict[str, str] = {}
    if ar.has("params"):
        pr = ar.sub("params")
        for k, t in pr.data.items():
            if not k.startswith("$"):
                raise pr.error("parameters are written $name", k)
            if t not in TYPES:
                raise pr.error(f"unknown type '{t}'{did_you_mean(t, TYPES)}; types are "
                               + ", ".join(TYPES), k)
            params[k[1:]] = t
    bound = dict.fromkeys(params)
    pre = []
    for i, x in enumerate(_list(ar, "pre")):
        lit = _literal(x, ar, ar.path + ("pre", i), consts, None)
        for e in lit[1:]:
            if e.kind == "var":
                bound.setdefault(e.value)
        pre.append(lit)
    choose: dict[str, Expr] = {}
    if ar.has("choose"):
        cr = ar.sub("choose")
        for k, v in cr.data.items():
            err = lambda m, k=k: cr.error(m, k)  # noqa: E731
            if not k.startswith("$"):
                raise err("choices are written $name")
            e = parse_expr(v, err)
            if e.kind != "call" or e.value not in CHOICES:
                raise err(f"a choice is one of {', '.join(CHOICES)}(...), got '{v}'"
                          + (did_you_mean(e.value, CHOICES) if e.kind == "call" else ""))
            _check_args(e, CHOICES[e.value][0], bound, consts, err)
            choose[k[1:]] = e
            bound[k[1:]] = None
    place: dict[str, Place] = {}
    if ar.has("place"):
        plr = ar.sub("place")
        for k, v in plr.data.items():
            if not k.startswith("$") or k[1:] not in params:
                raise plr.error("place keys are parameters of the action, written $name", k)
            place[k[1:]] = _placement(v, plr, k, bound, consts)
    uses = []
    for cr in ar.items("constraints") if ar.has("constraints") else []:
        if len(cr.data) != 1:
            raise cr.error("a constraint is a mapping {template: {arg: value, ...}}")
        tname, targs = next(iter(cr.data.items()))
        if tname not in templates:
            raise cr.error(f"unknown constraint template '{tname}'{did_you_mean(tname, templates)}",
                           tname)
        spec = templates[tname].ARGS
        sub = cr.sub(tname)
        for k in spec:
            if k not in sub.data and not templates[tname].optional(k):
                raise sub.error(f"missing argument '{k}' of {tname}")
        args = {}
        for k, v in sub.data.items():
            if k not in spec:
                raise sub.error(f"unknown argument '{k}' of {tname}{did_you_mean(k, spec)}", k)
            err = lambda m, k=k: sub.error(m, k)  # noqa: E731
            e = parse_expr(v, err)
            _check_expr(e, bound, consts, err)
            args[k] = e
        uses.append(ConstraintUse(tname, args, cr.marks.line(cr.path)))
    add = tuple(_literal(x, ar, ar.path + ("add", i), consts, bound)
                for i, x in enumerate(_list(ar, "add")))
    delete = tuple(_literal(x, ar, ar.path + ("del", i), consts, bound)
                   for i, x in enumerate(_list(ar, "del")))
    kinds = {p: ("object", None) for p in params}
    for v, e in choose.items():
        owner = e.args[0].value
        kinds[v] = (CHOICES[e.value][1], owner)
    return Action(name, params, tuple(pre), add, delete, choose, place, tuple(uses), kinds)


def _placement(v, plr: Reader, k: str, bound, consts) -> "Place":
    """``free``, ``{on_ground: $base}`` or ``{on: $support, base: $base}``, the last two with
    an optional ``turn: $turn``."""
    err = lambda m: plr.error(m, k)  # noqa: E731
    usage = ("a placement is 'free', {on_ground: $face, turn: $turn} or "
             "{on: $object, base: $face, turn: $turn} (turn optional)")
    if v == "free":
        return Place("free")
    if isinstance(v, dict) and "across" in v:
        return _across(v, plr.sub(k), bound, consts)
    if not isinstance(v, dict) or not ({"on_ground", "on"} & set(v)):
        raise err(f"{usage}, got {v!r}")
    sub = plr.sub(k)
    kind = "on_ground" if "on_ground" in v else "on"
    sub.only(("on_ground", "turn") if kind == "on_ground" else ("on", "base", "turn"),
             required=("on_ground",) if kind == "on_ground" else ("on", "base"))

    def var(key):
        e = parse_expr(v[key], lambda m: sub.error(m, key))
        if e.kind != "var" or e.value not in bound:
            raise sub.error(f"'{key}' takes a bound variable, got {v[key]!r}", key)
        return e.value
    base = var("on_ground" if kind == "on_ground" else "base")
    support = None
    if kind == "on":
        support = parse_expr(v["on"], lambda m: sub.error(m, "on"))
        if support.kind not in ("var", "const"):
            raise sub.error(f"'on' takes an object variable or constant, got {v['on']!r}", "on")
        _check_expr(support, bound, consts, lambda m: sub.error(m, "on"))
    return Place(kind, base, support, var("turn") if "turn" in v else None)


ACROSS_KINDS = {"across": "feature", "bottom": "var", "tip": "var", "at": "point",
                "facing": "face"}


def _across(v: dict, sub: Reader, bound, consts) -> Place:
    sub.only(tuple(ACROSS_KINDS), required=tuple(ACROSS_KINDS))
    args = {}
    for key, kind in ACROSS_KINDS.items():
        err = lambda m, key=key: sub.error(m, key)  # noqa: E731
        e = parse_expr(v[key], err)
        _check_expr(e, bound, consts, err)
        ok = {"feature": e.kind == "feature", "var": e.kind == "var",
              "point": e.kind == "call" and FUNCTIONS.get(e.value, ((), ""))[1] == "point",
              "face": e.kind == "feature" or (e.kind == "call"
                                              and FUNCTIONS.get(e.value, ((), ""))[1] == "face")}
        if not ok[kind]:
            raise err(f"'{key}' takes {'an [object, edge] pair' if kind == 'feature' else 'a ' + kind}"
                      f", got {v[key]!r}")
        args[key] = e
    return Place("across", args["bottom"].value, across=args)


def _check_args(e: Expr, kinds, bound, consts, err) -> None:
    if len(e.args) != len(kinds):
        raise err(f"{e.value} takes {len(kinds)} argument(s), got {len(e.args)}")
    for a in e.args:
        _check_expr(a, bound, consts, err)


def _check_expr(e: Expr, bound, consts, err) -> None:
    if e.kind == "var" and e.value not in bound:
        raise err(f"variable '${e.value}' is not bound here{did_you_mean(e.value, bound)}")
    if e.kind == "const" and e.value not in consts:
        raise err(f"unknown name '{e.value}'{did_you_mean(e.value, consts)}")
    if e.kind == "call":
        if e.value not in FUNCTIONS:
            raise err(f"unknown function '{e.value}'{did_you_mean(e.value, FUNCTIONS)}")
        _check_args(e, FUNCTIONS[e.value][0], bound, consts, err)
    if e.kind == "feature":
        for a in e.args:
            _check_expr(a, bound, consts, err)


def _infer_kinds(actions: list[Action], r: Reader) -> None:
    """Give variables bound by matching ``pre`` the kind their predicate's producer gave them,
    so that symmetry pruning knows which features of an object are already fixed."""
    sig: dict[tuple[str, int], tuple[str, int | None]] = {}
    for a in actions:
        for lit in a.add:
            names = [e.value for e in lit[1:]]
            for i, e in enumerate(lit[1:]):
                if e.kind == "var" and e.value in a.var_kinds:
                    kind, owner = a.var_kinds[e.value]
                    sig[(lit[0].value, i)] = (kind, names.index(owner) if owner in names else None)
    for a in actions:
        for lit in a.pre:
            names = [e.value for e in lit[1:]]
            for i, e in enumerate(lit[1:]):
                if e.kind == "var" and e.value not in a.var_kinds and (lit[0].value, i) in sig:
                    kind, oi = sig[(lit[0].value, i)]
                    a.var_kinds[e.value] = (kind, names[oi] if oi is not None else None)
