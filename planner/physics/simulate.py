"""The physics check of a lever plan in MuJoCo (DESIGN §5 "Physics check").

The scene is rebuilt from the plan's numbers: the ground; the load, free, at its pose, with its
slot cut out of its collision shape (``slot.Slot``) but the declared box's mass and inertia;
the fulcrum and the lever, free, at their planned poses. The robot is not simulated: its push
is a force along the planned direction at the planned hand point, fixed in the lever (the hand
follows the lever down). The scene first settles without the push; the push then ramps up
and is held, a slow servo's force capped at the force under test (``Servo``). The load
"tipped" when its tilt passes the tip-over angle the plan states; the push "stalled" when it
pressed with its whole cap for STALL_S and barely moved (the run ends there). The simulated
threshold force is found by bisection on the cap.

Contact settings follow ENGINEERING.md (stiff, low-slip): elliptic cones, impratio 10, a 2 ms
solref time constant; the lever push adds MuJoCo's noslip pass and a 0.5 ms step (TIMESTEP),
a structure stands with a 1 ms one (STAND_TIMESTEP). Frames, on request, are side views drawn
with matplotlib from the simulated poses (no OpenGL context needed on a headless machine).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import mujoco
import numpy as np
import trimesh

from ..inputs.catalog import make_mesh
from ..inputs.slot import make_slot
from .placements import placements, vehicles  # noqa: F401  (vehicles: re-exported)
from .shared_geometry import tip_over_angle
from .stroke import planned_force

# The lever push's step, and its noslip pass (MuJoCo's post-processing of the friction forces
# that removes the slip its soft friction cones allow). Without them the threshold was partly
# the simulator's (16 sweep designs and the examples, docs/measurements.md "A push without
# creep"): a contact held under its friction limit slipped slowly, so a push at a step crept
# where it should stand or go (sweep seed 33, capped at its 32.2 N peak, crept too slowly for
# the stall rule: threshold 34.2 N), and at a 1 ms step the servo's damper turned the lever's
# chatter on the slot ceiling into a force swinging between 0 and twice the need (the
# pedestal example, capped 20 % under its peak, got through on it). With both, the two are
# 0.9 % and 0.5 % under the model's peak, and a step halved again moves eight of eleven
# sweep designs by under 0.5 %, the others by 3-7 %.
TIMESTEP = 5e-4
NOSLIP_ITERATIONS = 20
# A structure's stand from rest (no push, no friction-limited equilibrium to creep from).
STAND_TIMESTEP = 1e-3
SETTLE_S = 0.5
# The push: the hand point is driven along the push direction at PUSH_SPEED by a stiff PD
# servo whose force is capped at the force under test, so the push is quasi-static (a held
# force would throw the load through the stroke's hard part on momentum gained in its easy
# part, and find a threshold below what a slow robot needs). It goes on for the planned
# stroke.s length twice over and 0.1 m more, plus HOLD_S.
PUSH_SPEED = 0.05        # m/s
SERVO_KP = 2.0e4         # N/m
SERVO_KD = 1.0e3         # N·s/m
# The servo's target runs ahead of the hand by at most the distance at which its spring
# reaches SERVO_LEAD times the cap moving at PUSH_SPEED (the damper takes SERVO_KD · speed of
# it): a push moving at its speed or stalled presses with its whole cap, and one that gets
# going again does not surge to catch up with a target that ran on while it stood (measured:
# sweep seed 41's push capped at 30.8 N stood 8 s at the slot ceiling's step while its target
# ran 0.4 m ahead; the catch-up threw the load through the fulcrum's far-edge step, where the
# model needs 61.4 N, and the bisection found 30.7 N "enough").
SERVO_LEAD = 1.25
# A push pressing with its whole cap for the last STALL_S, its hand travelling less than
# STALL_FRACTION of PUSH_SPEED's distance meanwhile, has stalled: the run ends there, not
# tipped. With rigid contacts it would stand for good; MuJoCo's soft ones let it creep on
# (the 50 kg example capped just under the slot ceiling's step: 0.007 rad in 16 s, and a
# threshold that did not converge with the time step or the contacts' stiffness,
# docs/physics.md), and the threshold was the force that creeps through in the time allowed.
# A hand that ran ahead of its target (the lever falling by itself) is not pressing: sweep
# seed 78's ran 8 cm ahead and stood while its target caught up. A 1 s window stopped the
# short-plank example at lift-off, where its planned force is just what the lift needs and
# the push starts at 0.3-1.4 mm/s.
STALL_S = 2.0
STALL_FRACTION = 0.1
HOLD_S = 1.0
# A tilt this far past the tip-over angle means the load went over (it then falls freely).
TIPPED_PAST_RAD = 0.05
BISECTION_STEPS = 10


class Servo:
    """The robot's push along its direction: a PD spring towards a target that moves at
    ``speed`` for ``push_s`` seconds, but never more than SERVO_LEAD · cap / SERVO_KP (and the
    damper's share at that speed) ahead of the hand; its force clipped to [0, cap]. The clock
    is set back by the time the hand stood (``lost``), so a push that stalls and gets going
    again goes on to its whole travel; where the lead never binds, the push is, to the last
    bit, the one a target running on the clock gives."""

    def __init__(self, cap_N: float, push_s: float, speed: float):
        self.cap, self.speed, self.end = cap_N, speed, push_s * speed
        self.lead = (SERVO_LEAD * cap_N + SERVO_KD * speed) / SERVO_KP
        self.k, self.lost, self.target = 0, 0.0, 0.0

    def force(self, s: float, v: float) -> float:
        """The force at the hand's travel ``s`` (m) and speed ``v`` (m/s); one step on."""
        t = min(self.k * TIMESTEP * self.speed - self.lost, self.end)
        if t > s + self.lead:
            self.lost += t - (s + self.lead)
            t = s + self.lead
        self.k, self.target = self.k + 1, t
        return float(np.clip(SERVO_KP * (t - s) - SERVO_KD * v, 0.0, self.cap))


@dataclass
class Run:
    force_N: float
    tipped: bool
    max_tilt_rad: float
    stalled: bool = False
    frames: list = field(default_factory=list)      # (t, {body: (R, p)}) when recorded


def _geoms(name: str, spec: dict, friction: float) -> str:
    """The body's collision geoms, named ``name/0``, ``name/1``... (``_pairs`` names them)."""
    mu = spec.get("friction", friction)
    fr = f'friction="{mu} 0.005 0.0001"'
    if spec["shape"] == "box" and spec.get("lift_depth"):
        slot = make_slot(spec["size"], spec["lift"], spec["lift_depth"])
        return "".join(f'<geom name="{name}/{i}" type="box" size="{_v(np.asarray(s) / 2)}" '
                       f'pos="{_v(c)}" {fr}/>' for i, (c, s) in enumerate(slot.parts))
    if spec["shape"] == "box":
        return (f'<geom name="{name}/0" type="box" size="{_v(np.asarray(spec["size"]) / 2)}" '
                f'{fr}/>')
    return f'<geom name="{name}/0" type="mesh" mesh="{name}_mesh" {fr}/>'


def _pairs(contact_friction: dict, n_geoms: dict) -> str:
    """A ``<contact>`` section giving the contacts between two bodies their own Coulomb
    coefficient: ``contact_friction`` {(body, body): mu}, ``"ground"`` for the ground plane;
    ``n_geoms``: each body's number of geoms. MuJoCo mixes two geoms' coefficients by their
    maximum, so one coefficient per object cannot give three contacts three coefficients;
    instead the bodies' own contacts are excluded and explicit pairs stand in for them, with
    the geoms' other contact settings."""
    out = []
    for (a, b), mu in contact_friction.items():
        names = []
        for body in (a, b):
            names.append(["ground"] if body == "ground" else
                         [f"{body}/{i}" for i in range(n_geoms[body])])
        out.append(f'<exclude body1="{_body(a)}" body2="{_body(b)}"/>')
        out += [f'<pair geom1="{g1}" geom2="{g2}" condim="4" solref="0.002 1" '
                f'friction="{mu} {mu} 0.005 0.0001 0.0001"/>'
                for g1 in names[0] for g2 in names[1]]
    return f'<contact>{"".join(out)}</contact>' if out else ""


def _body(name: str) -> str:
    return "world" if name == "ground" else name


def _v(a) -> str:
    return " ".join(f"{float(x):.9g}" for x in np.ravel(a))


def build_xml(plan: dict, static_fixed: bool = False, extra: list[dict] = (),
              contact_friction: dict | None = None, timestep: float | None = None,
              noslip: int | None = None) -> str:
    """The plan's scene as MJCF. ``static_fixed``: fixed objects are part of the world (a
    wall, a platform) rather than free bodies (a lever's load); ``extra``: more free boxes
    ({name, size, mass, position}), such as test vehicles; ``contact_friction``: {(body,
    body): mu} for contacts whose coefficient is not the objects' own (``_pairs``);
    ``timestep`` and ``noslip`` (iterations): the lever push's TIMESTEP and
    NOSLIP_ITERATIONS unless given."""
    timestep = TIMESTEP if timestep is None else timestep
    noslip = NOSLIP_ITERATIONS if noslip is None else noslip
    scene = plan["scene"]
    design = plan["design"]["objects"]
    mu = scene["friction"]
    assets, bodies, n_geoms = [], [], {}
    used = [n for n, s in scene["objects"].items() if s.get("fixed") or n in design]
    for name in used:
        spec = scene["objects"][name]
        pose = spec if spec.get("fixed") else design[name]
        mesh = make_mesh(spec["shape"], spec["size"], trimesh.load(spec["file"], force="mesh")
                         if spec["shape"] == "mesh" else None)
        geoms = _geoms(name, spec, mu)
        n_geoms[name] = geoms.count("<geom ")
        if spec["shape"] != "box":
            assets.append(f'<mesh name="{name}_mesh" vertex="{_v(mesh.convex_hull.vertices)}"/>')
        if static_fixed and spec.get("fixed"):
            bodies.append(f'<body name="{name}" pos="{_v(pose["position"])}" '
                          f'quat="{_v(pose["quaternion_wxyz"])}">{geoms}</body>')
            continue
        m = spec["mass_kg"]
        I = np.asarray(mesh.moment_inertia) * (m / float(mesh.mass))
        full = _v([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])
        bodies.append(
            f'<body name="{name}" pos="{_v(pose["position"])}" '
            f'quat="{_v(pose["quaternion_wxyz"])}">'
            f'<freejoint/><inertial pos="{_v(spec["com"])}" mass="{m}" fullinertia="{full}"/>'
            f'{geoms}</body>')
    for e in extra:
        bodies.append(
            f'<body name="{e["name"]}" pos="{_v(e["position"])}" '
            f'quat="{_v(e.get("quaternion_wxyz", [1, 0, 0, 0]))}"><freejoint/>'
            f'<geom type="box" size="{_v(np.asarray(e["size"]) / 2)}" mass="{e["mass"]}" '
            f'friction="{mu} 0.005 0.0001"/></body>')
    return (f'<mujoco model="smplan"><compiler angle="radian"/>'
            f'<option timestep="{timestep}" gravity="0 0 {-scene["gravity"]}" cone="elliptic" '
            f'impratio="10" integrator="implicitfast" noslip_iterations="{noslip}"/>'
            f'<default><geom solref="0.002 1" condim="4"/></default>'
            f'<asset>{"".join(assets)}</asset><worldbody>'
            f'<geom name="ground" type="plane" size="20 20 0.1" friction="{mu} 0.005 0.0001"/>'
            f'{"".join(bodies)}</worldbody>{_pairs(contact_friction or {}, n_geoms)}</mujoco>')


class LeverSim:
    """One plan's scene, reset and pushed with a given force as many times as asked."""

    def __init__(self, plan: dict, contact_friction: dict | None = None):
        self.plan = plan
        self.model = mujoco.MjModel.from_xml_string(
            build_xml(plan, contact_friction=contact_friction))
        self.data = mujoco.MjData(self.model)
        lever = next(n for n, o in plan["design"]["objects"].items() if o["role"] == "lever")
        self.load = next(n for n, s in plan["scene"]["objects"].items() if s.get("fixed"))
        mech = plan["mechanics"]
        self.lever_id = self.model.body(lever).id
        self.load_id = self.model.body(self.load).id
        o = plan["design"]["objects"][lever]
        R = _quat_R(o["quaternion_wxyz"])
        self.hand_L = R.T @ (np.array(mech["hand_point"]) - np.array(o["position"]))
        self.u = np.array(mech["push_direction"], float)
        st = mech.get("stroke") or {}
        self.tilt_needed = float(st.get("tilt_needed_rad") or _tip_over(plan, self.load))
        self.names = [self.model.body(i).name for i in range(1, self.model.nbody)]
        self.stroke_m = float(st.get("stroke_m") or 0.3)
        self.deadline: float | None = None
        # progress(text), if set, is told of each push before it runs (the CLI's line).
        self.progress = None
        self.pushes = 0

    def run(self, force_N: float, record: int = 0, observe=None) -> Run:
        """One push held at ``force_N``; raises ``Timeout`` past ``self.deadline``.
        ``observe(t, tilt, F)``, if given, is called after each step of the push with its
        time (s), the load's tilt and the servo's force (a caller recording contacts)."""
        self.pushes += 1
        if self.progress is not None:
            self.progress(f"MuJoCo push {self.pushes}, capped at {force_N:.4g} N")
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        mujoco.mj_forward(m, d)
        z0 = d.xmat[self.load_id].reshape(3, 3)[:, 2].copy()
        n_settle = int(SETTLE_S / TIMESTEP)
        push_s = (2.0 * self.stroke_m + 0.1) / PUSH_SPEED
        n_total = n_settle + int((push_s + HOLD_S) / TIMESTEP)
        every = int(0.05 / TIMESTEP) if record else 0        # 20 frames a second, thinned below
        tipped_at = None
        out = Run(force_N, False, 0.0)
        start = None
        servo = Servo(force_N, push_s, PUSH_SPEED)
        window = int(STALL_S / TIMESTEP)
        travel = np.zeros(n_total - n_settle)      # the hand's travel at each step of the push
        pressed = 0                     # steps since the servo pressed with less than its cap
        jac = np.zeros((3, m.nv))
        for k in range(n_total):
            _check(self.deadline, k)
            d.qfrc_applied[:] = 0.0
            R = d.xmat[self.lever_id].reshape(3, 3)
            point = d.xpos[self.lever_id] + R @ self.hand_L
            if k >= n_settle:
                if start is None:
                    start = point @ self.u
                mujoco.mj_jac(m, d, jac, None, point, self.lever_id)
                s, v = point @ self.u - start, float(self.u @ (jac @ d.qvel))
                F = servo.force(s, v)
                j = k - n_settle
                travel[j] = s
                pressed = pressed + 1 if 0 < force_N <= F else 0     # no push: no stall
                if pressed > window and not out.tipped and \
                        s - travel[j - window] < STALL_FRACTION * PUSH_SPEED * STALL_S:
                    out.stalled = True
                    break
                mujoco.mj_applyFT(m, d, F * self.u, np.zeros(3), point, self.lever_id,
                                  d.qfrc_applied)
            mujoco.mj_step(m, d)
            z = d.xmat[self.load_id].reshape(3, 3)[:, 2]
            tilt = float(np.arccos(np.clip(z @ z0, -1.0, 1.0)))
            out.max_tilt_rad = max(out.max_tilt_rad, tilt)
            if observe is not None and k >= n_settle:
                observe(k * TIMESTEP, tilt, F)
            if every and k % every == 0:
                out.frames.append((k * TIMESTEP, self.poses()))
            if tilt > self.tilt_needed + TIPPED_PAST_RAD and not out.tipped:
                out.tipped, tipped_at = True, k
            if out.tipped and (not record or k > tipped_at + int(1.0 / TIMESTEP)):
                break                        # recording: one second of the fall, then stop
        if record and len(out.frames) > record:
            pick = np.linspace(0, len(out.frames) - 1, record).round().astype(int)
            out.frames = [out.frames[i] for i in pick]
        return out

    def poses(self) -> dict:
        d = self.data
        return {n: (d.xmat[i + 1].reshape(3, 3).copy(), d.xpos[i + 1].copy())
                for i, n in enumerate(self.names)}

    def threshold(self, hi_N: float, known: dict[float, bool] | None = None) -> float | None:
        """The smallest held force that tips the load, to hi_N / 2**BISECTION_STEPS (0.1 %),
        or None if even 3x ``hi_N`` does not. ``known`` maps forces already run to whether
        they tipped: ``simulate``'s runs at the planned force and at 85 % of it leave 15 % of
        it to halve when the one tips and the other does not, 8 runs where the bracket from 0
        took 12 (a run that does not tip is 2 s of MuJoCo time or more)."""
        seen = dict(known or {})

        def tips(f: float) -> bool:
            if f not in seen:
                seen[f] = self.run(f).tipped
            return seen[f]
        hi = hi_N
        while not tips(hi):
            if hi >= 3 * hi_N:
                return None
            hi = min(1.5 * hi, 3 * hi_N)
        # From the largest force below that did not tip to the least above it that did: where
        # tipping is not monotonic in the force (sweep seed 13's design tips at 45.3 N, stalls
        # at 45.6 N and tips at 45.9 N), a force that tipped below one that did not is not
        # taken for the threshold.
        lo = max([f for f, t in seen.items() if f < hi and not t], default=0.0)
        hi = min(f for f, t in seen.items() if t and lo < f <= hi)
        if lo == 0.0 and tips(0.0):
            return 0.0
        while hi - lo > hi_N / 2 ** BISECTION_STEPS:
            mid = (lo + hi) / 2
            lo, hi = (lo, mid) if tips(mid) else (mid, hi)
        return hi


class Timeout(Exception):
    """The caller's deadline (``time.monotonic``) passed during a MuJoCo run."""


# MuJoCo steps between looks at the deadline (a step is ~10-50 µs).
DEADLINE_EVERY = 500


def _check(deadline: float | None, k: int) -> None:
    if deadline is not None and k % DEADLINE_EVERY == 0 and time.monotonic() > deadline:
        raise Timeout("the time budget ran out during a MuJoCo run")


def _quat_R(q) -> np.ndarray:
    R = np.zeros(9)
    mujoco.mju_quat2Mat(R, np.asarray(q, float))
    return R.reshape(3, 3)


def _tip_over(plan: dict, load: str) -> float:
    mech = plan["mechanics"]
    spec = plan["scene"]["objects"][load]
    c = _quat_R(spec["quaternion_wxyz"]) @ np.array(spec["com"]) + np.array(spec["position"])
    return tip_over_angle(np.array(mech["pivot_point"]), np.array(mech["pivot_axis"]), c)


def simulate(plan: dict, bisect: bool = True, n_frames: int = 0,
             deadline: float | None = None, progress=None) -> tuple[dict, list]:
    """Run the planned push; report whether the load tipped, the simulated threshold force and
    the predicted one. Returns the report and ``n_frames`` poses of the planned push, (time,
    {body: (R, p)}), for the caller to draw (``render.render_sim_frames``). Raises
    ``Timeout`` once ``deadline`` (``time.monotonic``) passes. ``progress(text)``, if given,
    is told of each MuJoCo run before it starts."""
    if plan.get("status") != "solved" or not plan.get("mechanics"):
        raise ValueError("simulate needs a solved lever plan")
    sim = LeverSim(plan)
    sim.deadline, sim.progress = deadline, progress
    F = planned_force(plan)
    at_plan = sim.run(F, record=n_frames)
    less = sim.run(0.85 * F)
    out = {"load": sim.load, "tilt_needed_rad": sim.tilt_needed, "planned_force_N": F,
           "tipped_with_planned_force": at_plan.tipped,
           "max_tilt_with_planned_force_rad": at_plan.max_tilt_rad,
           "stalled_with_planned_force": at_plan.stalled,
           "tipped_with_85_percent": less.tipped,
           "predicted_initial_force_N": plan["mechanics"]["hand_force_N"]}
    if bisect:
        thr = sim.threshold(F, {F: at_plan.tipped, 0.85 * F: less.tipped})
        out["simulated_threshold_N"] = thr
        out["prediction_error"] = None if not thr else (F - thr) / thr
    return out, at_plan.frames


# --- structures: does it stand? ------------------------------------------------------------

STAND_S = 2.0
# "Stood still": no object (test vehicles included) moved more than this from where it was
# placed, nor turned more than STILL_RAD. The contacts' softness sinks a box a fraction of a
# millimetre under load; a box that slides or tips moves centimetres within the 2 s.
STILL_M = 5e-3
STILL_RAD = 0.02


def simulate_structure(plan: dict, n_frames: int = 0, duration_s: float = STAND_S,
                       deadline: float | None = None, progress=None) -> tuple[dict, list]:
    """Build the design in MuJoCo with the fixed objects as part of the world and run it
    ``duration_s`` from rest once per vehicle placement (``placements.placements``: a vehicle
    at every tread's or plank's centre at once, then one alone at each tread corner or plank
    end), and report whether it stood still in each. The top-level figures are the worst
    run's (``stood``: in every run); ``runs`` lists them all. Returns the report and
    ``n_frames`` poses, (time, {body: (R, p)}), of one run for the caller to draw
    (``render.render_sim_frames``): the worst run if one did not stand, else the centre run
    (``frames_run`` in the report). Raises ``Timeout`` once ``deadline`` (``time.monotonic``)
    passes. ``progress(text)``, if given, is told of each run before it starts."""
    if plan.get("status") != "solved" or not plan.get("structure"):
        raise ValueError("simulate_structure needs a solved stairs, ramp or bridge plan")
    stands, runs = [], []
    every = placements(plan)
    for i, pl in enumerate(every):
        if progress is not None:
            progress(f"MuJoCo run {i + 1} of {len(every)}: {pl.label}")
        st = _stand(plan, list(pl.vehicles), n_frames, duration_s, deadline)
        stands.append(st)
        runs.append({"placement": pl.label, "spot": pl.spot, "on": pl.on, "stood": st.stood,
                     "max_displacement_m": st.max_displacement_m,
                     "max_rotation_rad": st.max_rotation_rad, "worst_object": st.worst_object,
                     "vehicle_boxes": [{k: v[k] for k in ("name", "size", "position",
                                                          "quaternion_wxyz")}
                                       for v in pl.vehicles]})
    # The worst run: one that did not stand before any that did, then the largest share of
    # the limits used by its worst object.
    worst = max(range(len(runs)), key=lambda i: (not stands[i].stood, stands[i].score))
    objects = {}                   # each body's largest displacement and turn over the runs
    for st in stands:
        for nm, (d, r) in st.objects.items():
            d0, r0 = objects.get(nm, (0.0, 0.0))
            objects[nm] = (max(d0, d), max(r0, r))
    shown = worst if not stands[worst].stood else 0
    out = {"kind": plan["structure"]["kind"], "duration_s": duration_s,
           "stood": all(st.stood for st in stands),
           "vehicle_mass_kg": plan["structure"].get("vehicle_mass_kg"),
           "vehicles": len(runs[0]["vehicle_boxes"]),
           "max_displacement_m": max(st.max_displacement_m for st in stands),
           "max_rotation_rad": max(st.max_rotation_rad for st in stands),
           "worst_object": stands[worst].worst_object, "worst_run": worst,
           "runs_stood": sum(st.stood for st in stands), "frames_run": shown,
           "still_limits": {"displacement_m": STILL_M, "rotation_rad": STILL_RAD},
           "objects": {nm: {"displacement_m": d, "rotation_rad": r}
                       for nm, (d, r) in objects.items()}, "runs": runs}
    return out, stands[shown].frames


@dataclass
class Stand:
    """One structure run: whether every free body stayed within STILL_M and STILL_RAD, the
    largest displacement and turn, the body that used most of its limits (``score``: that
    share, moved / STILL_M + turned / STILL_RAD), each body's (displacement_m, rotation_rad),
    and the recorded poses."""
    stood: bool
    max_displacement_m: float
    max_rotation_rad: float
    worst_object: str
    score: float
    objects: dict
    frames: list


def _stand(plan: dict, extra: list[dict], n_frames: int, duration_s: float,
           deadline: float | None) -> Stand:
    """One run from rest with the test vehicles ``extra``, recording ``n_frames`` poses."""
    model = mujoco.MjModel.from_xml_string(build_xml(plan, static_fixed=True, extra=extra,
                                                     timestep=STAND_TIMESTEP, noslip=0))
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    free = [i for i in range(1, model.nbody) if model.body_jntnum[i] > 0]
    names = [model.body(i).name for i in free]
    p0 = {i: data.xpos[i].copy() for i in free}
    R0 = {i: data.xmat[i].reshape(3, 3).copy() for i in free}
    moved = dict.fromkeys(names, 0.0)
    turned = dict.fromkeys(names, 0.0)
    n = int(duration_s / STAND_TIMESTEP)
    every = max(1, n // max(1, n_frames - 1)) if n_frames else 0
    recorded = []
    for k in range(n + 1):
        _check(deadline, k)
        if k:
            mujoco.mj_step(model, data)
        for i, name in zip(free, names):
            moved[name] = max(moved[name], float(np.linalg.norm(data.xpos[i] - p0[i])))
            dR = R0[i].T @ data.xmat[i].reshape(3, 3)
            turned[name] = max(turned[name], float(np.arccos(np.clip(
                (np.trace(dR) - 1) / 2, -1.0, 1.0))))
        if every and k % every == 0:
            recorded.append((k * STAND_TIMESTEP, {model.body(i).name: (
                data.xmat[i].reshape(3, 3).copy(), data.xpos[i].copy())
                for i in range(1, model.nbody)}))
    score = {nm: moved[nm] / STILL_M + turned[nm] / STILL_RAD for nm in names}
    worst = max(names, key=score.get)
    return Stand(all(moved[nm] <= STILL_M and turned[nm] <= STILL_RAD for nm in names),
                 max(moved.values()), max(turned.values()), worst, score[worst],
                 {nm: (moved[nm], turned[nm]) for nm in names}, recorded)
