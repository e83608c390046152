"""The constraint-template registry: the names a domain file may use, mapped to code.

A template turns resolved arguments (object names, ``Feature`` pairs, points, numbers) into
residuals on a node's ``Model``. Each class declares ``ARGS`` (argument -> kind) so a domain
file is checked when it is loaded, not when a search reaches the action.
"""
from __future__ import annotations

from .base import Feature, PointRef, Template, json_arg
from .clearance import AboveGround, ClearOf, InSlot, MinDistance
from .contact import EdgeOnFace, FaceOnFace, PointOnFace, SquareToFace
from .lever import LeverMoment, LeverStroke, StrokeStatics
from .reach import ReachBand
from .robot import Reachable, ReachableAlongStroke, HandInReach
from .stability import ComOverFace
from .structure import ColumnReach, LevelBridge, PlankLength, RaisedRamp, RampPlank, \
    SlopedBridge, StackStable, StairColumn, StairFoot, StairStep, SupportHeight

TEMPLATES: dict[str, type[Template]] = {t.NAME: t for t in (
    FaceOnFace, EdgeOnFace, PointOnFace, ComOverFace, MinDistance, AboveGround, LeverMoment,
    StrokeStatics, ReachBand, SquareToFace, Reachable, ReachableAlongStroke, HandInReach,
    ClearOf, InSlot,
    LeverStroke, StackStable, ColumnReach, StairStep, StairFoot, StairColumn, PlankLength, LevelBridge, SlopedBridge,
    RampPlank, SupportHeight, RaisedRamp)}
