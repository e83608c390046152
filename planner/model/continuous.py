"""The continuous problem of one search node: variables, object poses, residuals.

A child node copies its parent's model and appends, so constraints accumulate exactly as in the
seed's Algorithm 1 (``newConsts = state.consts ∪ action.consts``). Expressions are CasADi SX.
"""
from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from ..core.geometry import R_align, Rz, climb_frame, quat_to_R
from ..core.tolerances import TOL

if TYPE_CHECKING:       # for the annotations only: the problem's module imports trimesh
    from ..inputs.problem import Problem


@dataclass(frozen=True)
class Var:
    name: str
    lo: float              # range random restarts sample from
    hi: float
    # The range is a search device only (where an object is on the floor), not a property of
    # the problem: a proof (the LP's) must not use it.
    search: bool = False


# How far around the problem's anchors movable objects are sampled. Not a bound on designs:
# a design farther out is found when the anchors are (the goal's reach point), and the LP
# proofs leave these ranges out.
SCENE_MARGIN_M = 2.5


def scene_box(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """The floor box (x, y) searched for movable objects: see ``Model.scene_box``. A reach
    given without ``at.y`` names only its wall plane: it is anchored at the plane's point
    nearest the other anchors' middle (or the origin)."""
    pts = [np.asarray(o.p_WO[:2], float) for o in problem.objects if o.fixed]
    mid = np.mean(pts, axis=0) if pts else np.zeros(2)
    for k in reach_keys(problem):
        at = problem.goal[k]["at"]
        _, w, _ = climb_frame(problem.goal[k])
        p0 = np.array([float(at["x"]), float(at.get("y", 0.0))])
        pts.append(p0 if "y" in at else p0 + w[:2] * float(w[:2] @ (mid - p0)))
    if not pts:
        pts = [np.zeros(2)]
    P = np.array(pts)
    return P.min(axis=0) - SCENE_MARGIN_M, P.max(axis=0) + SCENE_MARGIN_M


def reach_keys(problem: Problem) -> list[str]:
    """The goal keys of kind ``reach`` the problem gives (the stairs' and ramp's ``reach``)."""
    return [k for k, spec in problem.domain.goal_keys.items()
            if spec.kind == "reach" and k in problem.goal]


def ground_yaw(problem: Problem) -> float:
    """The yaw in [0, pi/2) from which the quarter turns of an object on the ground count: a
    reach's ``facing`` modulo a quarter turn, so that boxes stand square to a turned climb
    (their treads, risers and lane then lie along it, and every stairs condition stays
    affine); 0 — the world's axes — when the goal has no reach. Exactly 0 for a climb along
    a world axis."""
    keys = reach_keys(problem)
    if not keys:
        return 0.0
    psi = float(float(problem.goal[keys[0]].get("facing", 0.0)) % (np.pi / 2))
    return 0.0 if min(psi, np.pi / 2 - psi) < 1e-12 else psi


def _positive_part(v):
    """max(0, v), written (v + |v|) / 2 so that a NaN stays NaN: CasADi's fmax(0, NaN) is 0,
    which would count a condition that cannot be evaluated (a lever that misses the load)
    as met."""
    return 0.5 * (v + ca.fabs(v))


@dataclass(frozen=True)
class Residual:
    """One scalar condition ``value OP limit`` of a named constraint instance."""
    constraint: str        # e.g. "edge_on_face[block1 +x+z, plank_long -z]"
    what: str              # e.g. "hand force"
    value: ca.SX
    op: str                # "<=", ">=" or "=="
    limit: float
    unit: str              # "m", "N", "" ...
    scale: float           # divides the violation before squaring (see Tolerances)
    margin: float = 0.0    # the solver aims this far inside an inequality
    polish: bool = False   # a limit the margin polish may tighten (the hand force's)
    hard: bool = False     # a geometric limit (a joint's range): a failed node's diagnosis
                           # holds it like the parent's constraints instead of bending it
    capacity: bool = False  # what the robot can give (a joint torque): blamed only when the
                            # node is feasible without every capacity limit
    device: bool = False   # a limit tightened as a search device (a tolerance box's margins):
                           # more than the design needs, so its failure proves nothing

    @functools.cached_property
    def _expr(self) -> ca.SX:
        if self.op == "==":
            return (self.value - self.limit) / self.scale
        if self.op == "<=":
            return _positive_part(self.value - (self.limit - self.margin)) / self.scale
        return _positive_part((self.limit + self.margin) - self.value) / self.scale

    def expr(self) -> ca.SX:
        """The scaled violation the solver drives to zero (built once per residual: a child
        node's model holds its parent's residuals)."""
        return self._expr

    def violation(self, value: float) -> float:
        """How far a numeric value is from meeting the condition (0 when met), in its unit."""
        if self.op == "==":
            return abs(value - self.limit)
        return max(0.0, value - self.limit) if self.op == "<=" else max(0.0, self.limit - value)

    def describe(self, value: float) -> str:
        unit = f" {self.unit}" if self.unit else ""
        shown = {"<=": ">", ">=": "<", "==": "!="}[self.op] if self.violation(value) > 0 else self.op
        return f"{self.constraint}: {self.what} {value:.4g}{unit} {shown} {self.limit:.4g}{unit}"


@dataclass
class Placement:
    kind: str                  # fixed | on_ground | on | free
    face: str | None = None    # the base face
    support: str | None = None  # what it rests on ("ground" or an object), when known
    turn: str | None = None    # the fixed quarter turn ("0", "90", ...), None if yaw is free
    z0: float | None = None    # height of the base face (constant for on_ground / on)
    edge: str | None = None    # across: the support's edge it crosses, at the edge's middle


# Quarter turns about the vertical, exact (no round-off in the constant rotations).
QUARTER = {"0": np.eye(3), "90": np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 1]]),
           "180": np.diag([-1.0, -1, 1]), "270": np.array([[0.0, 1, 0], [-1, 0, 0], [0, 0, 1]])}


def aligned_R(normal_O: np.ndarray, turn: str) -> np.ndarray:
    """The rotation that rests a face with outward normal ``normal_O`` face-down, turned by a
    quarter turn; entries within 1e-12 of an integer are snapped to it, so an axis-aligned box
    stays exactly axis-aligned and its pose exactly affine."""
    R = QUARTER[turn] @ R_align(np.asarray(normal_O, float), np.array([0.0, 0.0, -1.0]))
    near = np.round(R)
    return np.where(np.abs(R - near) < 1e-12, near, R)


@dataclass
class Model:
    problem: Problem
    vars: list[Var] = field(default_factory=list)
    syms: list[ca.SX] = field(default_factory=list)
    poses: dict[str, tuple] = field(default_factory=dict)         # name -> (R_WO, p_WO)
    placements: dict[str, Placement] = field(default_factory=dict)
    residuals: list[Residual] = field(default_factory=list)
    points: dict[tuple[str, str], ca.SX] = field(default_factory=dict)   # ("hand", lever) -> p_W
    quantities: dict[tuple[str, str], ca.SX] = field(default_factory=dict)  # ("hand_force", l)
    contacts: list[dict] = field(default_factory=list)             # with a symbolic "point"
    reports: dict[str, dict[str, ca.SX]] = field(default_factory=dict)
    constraint_keys: list[str] = field(default_factory=list)
    constraint_uses: list[dict] = field(default_factory=list)      # template + resolved args
    # (residuals, variables) before the first robot-pose constraint, when there is one: the
    # search can solve the design alone first (see search.SearchOptions.staged).
    stage_split: tuple[int, int] | None = None
    # Structures (stairs): the finished steps' top objects, wall first, and variables shared
    # by constraints of several actions (the climbing lane), by name.
    steps: list[str] = field(default_factory=list)
    named: dict[str, ca.SX] = field(default_factory=dict)
    dead: int | None = None        # index of a constant residual that fails (see ``add``)
    # Constraint uses left to build (``search.extend(defer_robot=True)``): the robot's pose
    # and what follows it, built by ``search.complete`` once the design holds.
    pending: list = field(default_factory=list)
    design_stage: "Model | None" = None    # this model before ``search.complete``

    def child(self) -> "Model":
        return Model(self.problem, list(self.vars), list(self.syms), dict(self.poses),
                     dict(self.placements), list(self.residuals), dict(self.points),
                     dict(self.quantities), list(self.contacts), dict(self.reports),
                     list(self.constraint_keys), list(self.constraint_uses), self.stage_split,
                     list(self.steps), dict(self.named))

    @property
    def nonlinear_placement(self) -> bool:
        """Whether some placed object's pose is not affine in the variables (a free pose, a
        yaw, a plank across an edge): the node cannot be a linear program."""
        return any(p.kind in ("free", "across") or (p.kind in ("on_ground", "on")
                                                     and p.turn is None)
                   for p in self.placements.values())

    def design_only(self) -> "Model":
        """This model cut before its node's late constraints (the robot's pose, the stroke's
        end state), which only append residuals and variables."""
        nr, nv = self.stage_split
        m = self.child()
        m.residuals, m.vars, m.syms = m.residuals[:nr], m.vars[:nv], m.syms[:nv]
        return m

    # --- variables and poses -----------------------------------------------------------

    def new_var(self, name: str, lo: float, hi: float, search: bool = False) -> ca.SX:
        s = ca.SX.sym(name)
        self.vars.append(Var(name, lo, hi, search))
        self.syms.append(s)
        return s

    @property
    def x(self) -> ca.SX:
        return ca.vertcat(*self.syms) if self.syms else ca.SX(0, 1)

    def scene_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Where movable objects are sampled, on the floor (x, y): SCENE_MARGIN_M around the
        problem's anchors — the fixed objects and the goal's points — or around the origin
        when it has none. A search device: the variables drawn from it are marked ``search``
        and no proof uses their range."""
        return scene_box(self.problem)

    def scene_frame(self) -> tuple[np.ndarray, np.ndarray]:
        """The scene box's centre and half sides. Floor positions are variables relative to
        the centre, so that a scene moved along the floor gives the same numbers to the
        solver (the same restarts, the same steps), not the same ones plus a large offset
        rounded differently."""
        lo, hi = self.scene_box()
        return (lo + hi) / 2, (hi - lo) / 2

    def pose(self, name: str):
        if name not in self.poses:
            o = self.problem.object(name)
            if not o.fixed:
                raise KeyError(f"object {name} is not placed yet")
            self.poses[name] = (ca.DM(o.R_WO), ca.DM(o.p_WO))
            self.placements[name] = Placement("fixed")
        return self.poses[name]

    def place_on_ground(self, name: str, face: str, turn: str | None = None) -> None:
        """Rest ``face`` of the object on the ground: pose (u, v, yaw) in the ground's frame.
        Contact holds by construction, which ENGINEERING.md measured ~5x faster than a free pose
        with a face-on-face residual. With ``turn`` the yaw is that quarter turn, not a
        variable: the pose is then affine in (u, v)."""
        self._rest(name, face, "ground", 0.0, turn)

    def place_on(self, name: str, face: str, support: str, turn: str | None = None) -> None:
        """Rest ``face`` of the object on the top face of ``support`` (fixed, or placed on the
        ground or on another object), at (u, v) on it: stacking."""
        top, z = self.top_of(support)
        self._rest(name, face, support, z, turn)

    def _rest(self, name: str, face: str, support: str, z: float, turn: str | None) -> None:
        body = self.problem.object(name).body
        f = body.faces[face]
        c, half = self.scene_frame()
        u = self.new_var(f"{name}.u", -half[0], half[0], search=True)
        v = self.new_var(f"{name}.v", -half[1], half[1], search=True)
        if turn is None:
            yaw = self.new_var(f"{name}.yaw", -np.pi, np.pi)
            R = Rz(yaw) @ ca.DM(R_align(f.normal_O, np.array([0.0, 0.0, -1.0])))
        else:
            R = aligned_R(f.normal_O, turn)
            psi = self.square_yaw(support)
            R = ca.DM(R if psi == 0.0 else Rz(psi) @ R)
        p = ca.vertcat(c[0] + u, c[1] + v, z) - R @ ca.DM(f.center_O)
        self.poses[name] = (R, p)
        self.placements[name] = Placement("on_ground" if support == "ground" else "on", face,
                                          support, turn, z)

    def square_yaw(self, support: str) -> float:
        """The yaw from which the quarter turns of an object resting on ``support`` count, in
        [0, pi/2): the support's own, so that a plank laid on a ledge, or a box stacked on a
        box, can lie square to it however the scene is turned (measured: the bridge example
        turned 0.7 rad took the sloped bridge, its level plank unable to lie along the turned
        docks); on the ground, ``ground_yaw`` (a turned climb's, else the world's axes); 0 on
        a support whose yaw is a variable. Exactly 0 for a support square to the world, so an
        axis-aligned scene's poses stay exactly affine."""
        if support == "ground":
            return ground_yaw(self.problem)
        R = self.pose(support)[0]
        if not (isinstance(R, ca.DM) or (isinstance(R, ca.SX) and R.is_constant())):
            return 0.0
        R = np.array(ca.DM(R), dtype=float)
        # Square to its body axes when one of them is vertical (a box or prism on a face);
        # otherwise (a mesh whose top facet is oblique in its frame) it has no axes to be
        # square to: the world's.
        k = int(np.argmax(np.abs(R[2, :])))
        if abs(R[2, k]) < 1 - 1e-9:
            return 0.0
        j = (k + 1) % 3
        psi = float(np.arctan2(R[1, j], R[0, j]) % (np.pi / 2))
        return 0.0 if min(psi, np.pi / 2 - psi) < 1e-12 else psi

    def top_of(self, name: str) -> tuple[str, float]:
        """The upward face of an object resting on a face (or fixed), and its height."""
        o = self.problem.object(name)
        pl = self.placements.get(name)
        if o.fixed:
            self.pose(name)
            up = max(o.body.faces.values(), key=lambda f: float((o.R_WO @ f.normal_O)[2]))
            if (o.R_WO @ up.normal_O)[2] < 1 - 1e-9:
                raise ValueError(f"{name} has no horizontal top face to stack on")
            return up.name, float((o.R_WO @ up.center_O + o.p_WO)[2])
        if pl is None or pl.z0 is None:
            raise ValueError(f"{name} is not resting on a face: nothing can be stacked on it")
        top = o.body.opposite_face(pl.face)
        return top, pl.z0 + float(o.body.height_on(pl.face, o.body.faces[top].center_O)[0])

    def supported_by(self, name: str) -> list[str]:
        """Everything resting on ``name``, directly or through others."""
        out, todo = [], [name]
        while todo:
            s = todo.pop()
            for n, pl in self.placements.items():
                if pl.support == s and n not in out:
                    out.append(n)
                    todo.append(n)
        return out

    def column(self, top: str) -> list[str]:
        """The stack under ``top``, top first, down to the object on the ground (or a fixed
        one)."""
        out = [top]
        while (pl := self.placements.get(out[-1])) and pl.support not in (None, "ground") \
                and self.placements[pl.support].kind != "fixed":
            out.append(pl.support)
        return out

    def place_across(self, name: str, bottom: str, tip: str, edge, at_W: np.ndarray,
                     facing) -> bool:
        """Rest plank ``name`` on its face ``bottom`` across the top ``edge`` (a Feature) of an
        object already on the ground, square to the face ``facing`` (of a fixed object), with
        its opposite face through the point ``at_W`` near its ``tip`` end: a lever under a
        load's lift point. Returns False (placing nothing) where the geometry below does not
        apply; the caller then places the object free.

        Coordinates in which the contacts hold by construction (ENGINEERING.md measured this
        kind of parametrisation ~5x faster than free poses with contact residuals, and the
        search's restarts then start on the contact manifold instead of anywhere): with h the
        facing face's horizontal outward normal, the fulcrum edge lies across h, level, at a
        distance ``contact`` along h from the point; the plank lies in the vertical plane
        through the point, touching the edge with its bottom face and the point with its top
        face, which fixes its slope; ``bite`` is the point's distance from the tip end. The
        fulcrum's own ground coordinates (u, v, yaw) become functions of ``contact`` in every
        expression already built. Lateral offsets are fixed at the centre (the plank's centre
        line through the point, crossing the edge at its middle): the lever's statics do not
        depend on them (every force lies in that vertical plane and every moment is about an
        axis across it), and each lateral condition is best met centred."""
        prob = self.problem
        f_name = edge.obj
        pl_f = self.placements.get(f_name)
        body = prob.object(name).body
        fb = prob.object(f_name).body
        load = prob.object(facing.obj)
        if pl_f is None or pl_f.kind != "on_ground" or pl_f.turn is not None or not load.fixed:
            return False
        face = load.body.faces[facing.name]
        n_W = load.R_WO @ face.normal_O
        if abs(n_W[2]) > 1e-9 or body.shape != "box":
            return False
        h = np.array([n_W[0], n_W[1], 0.0]) / np.hypot(n_W[0], n_W[1])
        e = np.cross([0.0, 0.0, 1.0], h)
        # The fulcrum at yaw 0 on its base face, its base face centre at the origin.
        Ra = R_align(fb.faces[pl_f.face].normal_O, np.array([0.0, 0.0, -1.0]))
        ed = fb.edges[edge.name]
        c_face = fb.faces[pl_f.face].center_O
        p0, p1 = Ra @ (ed.p0_O - c_face), Ra @ (ed.p1_O - c_face)
        scale = float(max(fb.extents_m))
        if abs(p0[2] - p1[2]) > 1e-9 * scale:
            return False
        z_e = float(p0[2])
        e1 = (p1 - p0) / np.linalg.norm(p1 - p0)
        A = np.asarray(at_W, float)
        dz = z_e - float(A[2])
        # The fulcrum's body goes where the plank's underside rises away from the edge: towards
        # the robot (+h) when the edge stands above the point, else towards the load.
        side = 1.0 if dz >= 0 else -1.0
        yaw = float(np.arctan2(e[1], e[0]) - np.arctan2(e1[1], e1[0]))
        G = Ra @ (fb.com_O - c_face) - p0
        if h @ (Rz(yaw) @ G) * side < -1e-9 * scale:
            yaw += np.pi
        yaw = float(np.arctan2(np.sin(yaw), np.cos(yaw)))
        Rf = Rz(yaw)
        e_edge = Rf @ e1
        # The plank's section: thickness t across its bottom face, length L.
        n_bot, n_tip = body.faces[bottom].normal_O, body.faces[tip].normal_O
        t = float(body.extents_m[int(np.argmax(np.abs(n_bot)))])
        L = float(body.extents_m[body.long_axis])
        if abs(abs(n_tip[body.long_axis]) - 1) > 1e-9:
            return False
        depth = load.slot.depth_m if load.slot is not None else 0.02
        plane_gap = float(h @ (A - (load.R_WO @ face.center_O + load.p_WO)))
        x_c = self.new_var(f"{name}.contact", max(0.0, -plane_gap) + t, L)
        b = self.new_var(f"{name}.bite", 0.0, depth)
        hz = (ca.DM(h), ca.DM([0.0, 0.0, 1.0]))
        # The underside's inward normal m (in the h-z plane) makes the edge line's distance
        # from the point equal to t, on the side where the plank lies above the edge.
        rho = ca.sqrt(x_c ** 2 + dz ** 2)
        beta = ca.atan2(-dz, -x_c) - ca.acos(ca.fmin(t / rho, 1.0))
        m_h, m_z = ca.cos(beta), ca.sin(beta)
        d_W = m_z * hz[0] - m_h * hz[1]                  # tip -> effort end
        m_W = m_h * hz[0] + m_z * hz[1]                  # bottom face -> top face
        C = ca.DM(A) + x_c * hz[0] + dz * hz[1]          # where the edge crosses the plane
        # The fulcrum: its edge's middle at C.
        p0_W = C - (ed.length_m / 2) * ca.DM(e_edge)
        uv = p0_W - ca.DM(Rf @ p0)
        c, _ = self.scene_frame()        # the fulcrum's (u, v) are relative to the box's centre
        self.reparametrize(self.var_indices(f_name), [uv[0] - c[0], uv[1] - c[1], ca.SX(yaw)])
        # The plank: tip face outward along -d, bottom face outward along -m.
        B = np.column_stack([n_tip, n_bot, np.cross(n_tip, n_bot)])
        R = ca.horzcat(-d_W, -m_W, ca.cross(d_W, m_W)) @ ca.DM(B.T)
        p = ca.DM(A) + (L / 2 - b) * d_W - (t / 2) * m_W
        self.poses[name] = (R, p)
        self.placements[name] = Placement("across", bottom, f_name, None, None, edge.name)
        return True

    def var_indices(self, name: str) -> list[int]:
        """The variables of an object's placement (named ``name.*``), by index."""
        return [i for i, v in enumerate(self.vars) if v.name.split(".")[0] == name]

    def reparametrize(self, idx: list[int], new: list) -> None:
        """Replace the variables at ``idx`` by expressions ``new`` (of other variables) in
        everything built so far, and drop them."""
        o = ca.vertcat(*[self.syms[i] for i in idx])
        nw = ca.vertcat(*[ca.SX(v) for v in new])
        sub = lambda e: ca.substitute(e, o, nw) if isinstance(e, ca.SX) else e  # noqa: E731
        self.residuals = [dataclasses.replace(r, value=sub(r.value)) for r in self.residuals]
        self.poses = {k: (sub(R), sub(p)) for k, (R, p) in self.poses.items()}
        self.points = {k: sub(v) for k, v in self.points.items()}
        self.quantities = {k: sub(v) for k, v in self.quantities.items()}
        self.contacts = [{**c, "point": sub(c["point"])} for c in self.contacts]
        self.reports = {k: {kk: sub(v) for kk, v in rep.items()} for k, rep in
                        self.reports.items()}
        self.named = {k: sub(v) for k, v in self.named.items()}
        keep = [i for i in range(len(self.syms)) if i not in set(idx)]
        self.vars = [self.vars[i] for i in keep]
        self.syms = [self.syms[i] for i in keep]
        for i, r in enumerate(self.residuals):
            v = r.value
            if self.dead is None and (not isinstance(v, ca.SX) or v.is_constant()) and \
                    r.violation(float(ca.DM(v))) > TOL.check_slack:
                self.dead = i

    def place_free(self, name: str) -> None:
        """A free pose: position and a quaternion normalised inside R(q); one residual fixes the
        quaternion's scale, which LM would otherwise wander along."""
        c, half = self.scene_frame()
        ext = float(max(self.problem.object(name).body.extents_m))
        pos = [c[0] + self.new_var(f"{name}.x", -half[0], half[0], search=True),
               c[1] + self.new_var(f"{name}.y", -half[1], half[1], search=True),
               self.new_var(f"{name}.z", 0.0, ext, search=True)]
        q = [self.new_var(f"{name}.q{i}", -1.0, 1.0) for i in "wxyz"]
        qv = ca.vertcat(*q)
        self.poses[name] = (quat_to_R(qv), ca.vertcat(*pos))
        self.placements[name] = Placement("free")
        self.residuals.append(Residual(f"pose[{name}]", "quaternion norm", ca.dot(qv, qv), "==",
                                       1.0, "", 1.0))

    # --- geometry in the world --------------------------------------------------------

    def point_W(self, name: str, p_O) -> ca.SX:
        R, p = self.pose(name)
        return R @ ca.DM(np.asarray(p_O, float)) + p

    def dir_W(self, name: str, v_O) -> ca.SX:
        R, _ = self.pose(name)
        return R @ ca.DM(np.asarray(v_O, float))

    def add(self, r: Residual) -> None:
        self.residuals.append(r)
        v = r.value
        if self.dead is None and not r.device and (not isinstance(v, ca.SX) or
                                                   v.is_constant()):
            # A condition the discrete choices alone decide (a column's height): if it fails,
            # no solve can help, and the search skips the rest of the node's constraints.
            if r.violation(float(ca.DM(v))) > TOL.check_slack:
                self.dead = len(self.residuals) - 1


def length_residual(constraint: str, what: str, value, op: str, limit: float,
                    margin: float = 0.0, device: bool = False) -> Residual:
    return Residual(constraint, what, value, op, float(limit), "m", TOL.length_scale_m, margin,
                    device=device)
