"""Grounding: the applicable actions of a state, with class and feature-symmetry pruning.

A state is a frozenset of literal tuples (``("fulcrum", "block1", "-x")``); applying an action
is ``(state - del) | add``, as in pyperplan. Initially every movable object is ``free`` and
every fixed one ``fixed``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.errors import ProblemError
from ..inputs.domain import CHOICES, TYPES, Action, Expr
from ..inputs.problem import Problem
from ..model.constraints import TEMPLATES, Feature, PointRef
from ..model.continuous import aligned_R

Literal = tuple[str, ...]


@dataclass(frozen=True)
class GroundAction:
    action: Action
    binding: tuple[tuple[str, str], ...]       # (var, value) in binding order

    @property
    def args(self) -> dict[str, str]:
        return dict(self.binding)

    def __str__(self) -> str:
        return f"{self.action.name}({', '.join(f'{k}={v}' for k, v in self.binding)})"

    def key(self, tokens: dict[str, str]) -> str:
        """As ``str``, with objects named by their tokens (``Problem.tokens``)."""
        return f"{self.action.name}({', '.join(f'{k}={tokens.get(v, v)}' for k, v in self.binding)})"


def path_key(problem: Problem, path) -> str:
    """A node's name-free key, which seeds its restarts: a renamed problem gets the same."""
    return " ; ".join(ga.key(problem.tokens) for ga in path)


def initial_state(problem: Problem) -> frozenset[Literal]:
    objs = {("fixed" if o.fixed else "free", o.name) for o in problem.objects}
    return frozenset(objs | _ground_facts(problem, problem.domain.init))


def goal_literals(problem: Problem) -> frozenset[Literal]:
    return _ground_facts(problem, problem.domain.goal)


def _ground_facts(problem: Problem, lits) -> frozenset[Literal]:
    consts = constants(problem)
    return frozenset(tuple([lit[0].value] + [consts[e.value] for e in lit[1:]]) for lit in lits)


def constants(problem: Problem) -> dict[str, str]:
    out = {}
    for c, k in problem.domain.constants.items():
        key, _, part = k.partition(".")
        out[c] = problem.goal[key][part] if part else problem.goal[key]
    return out


def apply(state: frozenset, ga: GroundAction, consts: dict) -> frozenset:
    b = {**consts, **ga.args}
    ground = lambda lit: tuple([lit[0].value] + [b[e.value] for e in lit[1:]])  # noqa: E731
    return (state - {ground(x) for x in ga.action.delete}) | {ground(x) for x in ga.action.add}


def applicable(problem: Problem, state: frozenset, prune: bool = True):
    """Yield the ground actions whose preconditions hold in ``state``, in a fixed order. With
    ``prune``, interchangeable objects (same class, untouched) are tried once, and features
    related by a symmetry of their object are tried once."""
    consts = constants(problem)
    objs = problem.objects
    # Untouched: still free and named by no other fact. A used object no fact names any more
    # (a box under a stack) is not interchangeable with the free members of its class.
    mentioned = {a for lit in state if lit[0] != "free" for a in lit[1:]}
    mentioned |= {o.name for o in objs if ("free", o.name) not in state}
    for action in problem.domain.actions:
        for binding in _param_bindings(action, objs, mentioned, prune):
            for full in _match_pre(action.pre, 0, binding, state, consts, problem.tokens):
                yield from _choices(problem, action, full, prune)


def _param_bindings(action: Action, objs, mentioned: set, prune: bool):
    names = list(action.params)
    pools = []
    for var in names:
        test = TYPES[action.params[var]]
        # Longest objects first: a longer lever gives more advantage, a taller block more
        # height, so the first design found tends to have the larger margin.
        pools.append(sorted((o for o in objs if test(o)), key=lambda o: -max(o.body.extents_m)))

    def rec(i, chosen: list):
        if i == len(names):
            yield dict(zip(names, (o.name for o in chosen)))
            return
        seen_classes = set()
        for o in pools[i]:
            if any(o.name == c.name for c in chosen):
                continue
            if prune and o.name not in mentioned:
                # Untouched members of one class are interchangeable: try the first only.
                if o.class_id in seen_classes:
                    continue
                seen_classes.add(o.class_id)
            yield from rec(i + 1, chosen + [o])
    yield from rec(0, [])


def _match_pre(pre, i, binding: dict, state, consts, tokens: dict):
    if i == len(pre):
        yield dict(binding)
        return
    lit = pre[i]
    pred = lit[0].value
    # In the objects' canonical order, not their names' (``Problem.tokens``).
    tok = lambda f: tuple(tokens.get(a, a) for a in f)  # noqa: E731
    for fact in sorted((f for f in state if f[0] == pred and len(f) == len(lit)), key=tok):
        b = dict(binding)
        ok = True
        for e, v in zip(lit[1:], fact[1:]):
            want = consts.get(e.value) if e.kind == "const" else b.get(e.value)
            if want is None and e.kind == "var":
                b[e.value] = v
            elif want != v:
                ok = False
                break
        if ok:
            yield from _match_pre(pre, i + 1, b, state, consts, tokens)


def _choices(problem: Problem, action: Action, binding: dict, prune: bool):
    order = list(binding.items())
    vars_ = list(action.choose)

    def rec(i, b: dict, order):
        if i == len(vars_):
            yield GroundAction(action, tuple(order))
            return
        var = vars_[i]
        call = action.choose[var]
        owner = b[call.args[0].value]
        body = problem.object(owner).body
        kind = CHOICES[call.value][1]
        values = _generate(problem, call, b)
        fixed = tuple((action.var_kinds[v][0], b[v]) for v in b
                      if v in action.var_kinds and action.var_kinds[v][0] in ("face", "edge")
                      and b.get(action.var_kinds[v][1]) == owner)
        for val in values:
            if prune and not problem.object(owner).fixed and kind != "turn":
                images = {body.canonical(kind, val, fixed)} & set(values)
                if images and min(images) != val:
                    continue
            yield from rec(i + 1, {**b, var: val}, order + [(var, val)])
    yield from rec(0, dict(binding), order)


def _generate(problem: Problem, call: Expr, b: dict) -> list[str]:
    body = problem.object(b[call.args[0].value]).body
    if call.value == "faces":
        return list(body.faces)
    if call.value == "top_edges":
        return body.top_edges(b[call.args[1].value])
    if call.value == "long_faces":
        return body.long_faces()
    if call.value == "end_faces":
        return body.end_faces()
    if call.value == "bases":
        # Tallest first: a stair column reaches its height with fewer boxes, and the first
        # design found tends to use fewer objects. Ties keep the faces' own order.
        return sorted(body.faces, key=lambda f: -float(np.max(body.height_on(
            f, body.vertices_O))))
    if call.value == "turns":
        return quarter_turns(body, b[call.args[1].value])
    raise KeyError(call.value)


def quarter_turns(body, base: str) -> list[str]:
    """The quarter turns about the vertical that give distinct placements of ``body`` on
    ``base``: a turn by 180 degrees maps a box with a centred mass onto itself, and by 90
    degrees too when its footprint is square."""
    R = aligned_R(body.faces[base].normal_O, "0")
    ext = np.abs(R) @ body.extents_m
    com = R @ (body.com_O - body.mesh.bounds.mean(axis=0))
    scale = float(max(body.extents_m))
    if np.any(np.abs(com[:2]) > 1e-9 * scale) or body.shape != "box":
        return ["0", "90", "180", "270"]
    return ["0"] if abs(ext[0] - ext[1]) <= 1e-9 * scale else ["0", "90"]


# --- constraint arguments -----------------------------------------------------------------

def resolve_args(problem: Problem, template: str, args: dict[str, Expr], b: dict) -> dict:
    kinds = TEMPLATES[template].ARGS
    out = {}
    for k, e in args.items():
        out[k] = resolve(problem, e, b, kinds[k])
    for k, default in TEMPLATES[template].OPTIONAL.items():
        out.setdefault(k, default)
    return out


def resolve(problem: Problem, e: Expr, b: dict, kind: str):
    consts = constants(problem)
    if e.kind == "num":
        return e.value
    if e.kind == "var":
        return b[e.value]
    if e.kind == "const":
        return consts[e.value]
    if e.kind == "feature":
        return Feature(resolve(problem, e.args[0], b, "object"),
                       resolve(problem, e.args[1], b, kind), kind)
    if e.kind == "ref":
        head, key = e.value
        return _ref(problem, head, key)
    obj_name = resolve(problem, e.args[0], b, "object")
    o = problem.object(obj_name)
    if e.value == "opposite":
        return Feature(obj_name, o.body.opposite_face(resolve(problem, e.args[1], b, "face")))
    if e.value in ("lift_point", "lift_face"):
        if o.lift_O is None:
            raise ProblemError(f"object '{obj_name}' needs a 'lift' point for the "
                               f"{problem.domain.name} domain", file=str(problem.file),
                               line=o.line, key=f"objects.{obj_name}")
        if e.value == "lift_point":
            return PointRef("lift", obj_name, tuple(float(v) for v in o.lift_O))
        return Feature(obj_name, o.body.nearest_face(o.lift_O))
    if e.value == "hand":
        return PointRef("hand", obj_name)
    raise KeyError(e.value)


def _ref(problem: Problem, head: str, key: str):
    if head == "goal" and key in problem.goal:
        return problem.goal[key]
    if head == "world" and key in ("friction", "gravity"):
        if key == "friction" and problem.tolerance.friction is not None:
            # Friction known only to a range: the design is planned with its low end (the
            # contacts' friction ratios are worst there) and re-checked at both ends.
            return problem.tolerance.friction[0]
        return {"friction": problem.world.friction, "gravity": problem.world.gravity_mps2}[key]
    if head == "robot" and problem.robot is not None:
        if key == "reach_band":
            return problem.robot.reach_band_m
        if key == "max_hand_force":
            return problem.robot.max_hand_force_N
    hint = " (the problem names no robot)" if head == "robot" and problem.robot is None else ""
    raise ProblemError(f"the domain refers to {head}.{key}, which this problem does not give"
                       + hint, file=str(problem.file), key=head if head != "world" else "world")


def check_static_args(problem: Problem) -> None:
    """Resolve every argument that needs no search (references, functions of constants) once,
    at load time, so a missing lift point or robot is a bad-input error, not a search failure."""
    for action in problem.domain.actions:
        for use in action.constraints:
            if TEMPLATES[use.template].ROBOT_POSE and (problem.robot is None
                                                       or problem.robot.chain is None):
                what = "names no robot" if problem.robot is None else \
                    f"robot '{problem.robot.name}' has no kinematics"
                raise ProblemError(f"the {problem.domain.name} domain solves the robot's push "
                                   f"pose ({use.template}), but the problem {what}",
                                   file=str(problem.file), key="robot")
            for k, e in use.args.items():
                if _is_static(e):
                    resolve(problem, e, {}, TEMPLATES[use.template].ARGS[k])


def _is_static(e: Expr) -> bool:
    if e.kind == "var":
        return False
    return all(_is_static(a) for a in e.args)


