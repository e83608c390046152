"""What every constraint template is built on: the ``Template`` class the registry's entries
derive from, and the argument values a domain's uses resolve to (``Feature``, ``PointRef``).
Apart from the registry (``planner.model.constraints``) so that the templates import it and the
registry imports the templates, one way.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Feature:
    obj: str
    name: str
    kind: str = "face"       # face | edge

    def __str__(self) -> str:
        return f"{self.obj} {self.name}"

    def json(self) -> list:
        return [self.obj, self.name]


@dataclass(frozen=True)
class PointRef:
    """A point fixed in an object's frame (a load's lift point) or named by another
    constraint of the node (``hand``)."""
    kind: str                 # lift | hand
    obj: str
    p_O: tuple | None = None

    def __str__(self) -> str:
        return f"{self.kind}({self.obj})"

    def json(self) -> dict:
        return {"kind": self.kind, "object": self.obj}


class Template:
    NAME = ""
    ARGS: dict[str, str] = {}
    OPTIONAL: dict[str, object] = {}
    ROBOT_POSE = False        # adds the robot's push pose (solved after the design when staged)
    PRUNE = False             # a necessary condition of the search (what the unused objects
                              # could still add), not a property of the design: not written
                              # into the plan nor re-checked
    LATE = False              # solved after the node's other constraints when staged, so that
                              # a failure says it was this one (the stroke's end state)
    SEARCH_ONLY = False       # a condition the search imposes so that it finds designs the
                              # re-check accepts, where the re-check checks the real thing
                              # itself: not written into the plan nor re-checked

    @classmethod
    def optional(cls, arg: str) -> bool:
        return arg in cls.OPTIONAL

    @classmethod
    def label(cls, args: dict) -> str:
        shown = ", ".join(str(args[k]) for k in cls.ARGS if k in args and not isinstance(
            args[k], (float, int, tuple)))
        return f"{cls.NAME}[{shown}]"

    @classmethod
    def label_in(cls, model, args: dict) -> str:
        """The label within a node: a template whose meaning depends on what the node holds
        (the step above, the boxes still unused) says so here, since the infeasible-set cache
        compares constraints by label."""
        return cls.label(args)

    @classmethod
    def build(cls, model, args: dict, label: str) -> None:
        raise NotImplementedError

    @classmethod
    def certify(cls, model, args: dict, deadline: float | None = None) -> str | None:
        """A proof that no point of ``model`` (a node whose constraints include this use)
        meets this template's conditions, as a message; None when there is none, or none
        found by the ``deadline`` (``time.monotonic``). Templates whose conditions reduce to
        few enough dimensions give one (``lever_moment``): by default their ``refutation``,
        run alone."""
        job = cls.refutation(model, args)
        return None if job is None else job.refute([job], deadline)[0]

    @classmethod
    def refutation(cls, model, args: dict):
        """``certify``'s work as an object whose ``refute(jobs, deadline)`` runs many
        nodes' at once, a message or None for each (``lever_bound.Refutation``: one numpy
        pass for every node's boxes), or None."""
        return None


def json_arg(v):
    if isinstance(v, (Feature, PointRef)):
        return v.json()
    if isinstance(v, tuple):
        return [json_arg(x) for x in v]
    if isinstance(v, np.ndarray):
        return v.tolist()
    return v
