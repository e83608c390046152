"""The lever's stroke as frames to scrub through: per step of the plan's
``mechanics.stroke.samples`` (the load's tilt and the hand force there), the load turned about
its pivot edge, the lever turned about the fulcrum edge (or, once it comes down on the
fulcrum's face, about that face's far edge) until it touches the load again
(``stroke.lever_turns``), the hand point carried with the lever and the robot's pose
re-solved for it (``stroke.robot_reach``, as the re-check follows the stroke).

Nothing is re-planned: the tilts and forces are the plan's, the geometry its poses'.
"""
from __future__ import annotations

import numpy as np

from ..checks.verify import lever_setup
from ..physics import stroke
from ..robots import robot_config
from .poses import pose7, rounded, turned
from .robot import capsules, has_chain


def lever_use(plan: dict) -> dict | None:
    """The design's ``lever_moment`` constraint (its arguments name load, lever, fulcrum)."""
    for use in (plan.get("design") or {}).get("constraints", []):
        if use["template"] == "lever_moment":
            return use
    return None


def stroke_frames(plan: dict, sc) -> dict | None:
    """``{"load", "lever", "tilt_needed_rad", "max_force_N", "pivot", "pivot_axis",
    "fulcrum_edge_point", "fulcrum_edge_axis", "frames": [...]}`` for a lever plan, or None.
    Each frame: ``tilt_rad``, ``turn_rad`` (the lever about the fulcrum edge),
    ``hand_force_N``, ``poses`` of load and lever, the ``hand`` point, the load's ``com``,
    the tip's ``contact`` point and its kind, ``pushing`` (false once the load goes on by
    itself), and the ``robot`` capsules (None without a kinematic robot). ``sc`` is the plan's
    scene (``scene.Scene``)."""
    use = lever_use(plan)
    mech = plan.get("mechanics") or {}
    st = mech.get("stroke")
    if use is None or not st or not st.get("samples"):
        return None
    a = use["args"]
    load, lever = a["load"], a["lever_face"][0]
    setup, _, _ = lever_setup(sc, a)
    q = setup.q
    thetas = [s[0] for s in st["samples"]]
    turns = stroke.lever_turns(setup, thetas)
    e_C = q.e_C * np.sign(np.cross(q.e_C, q.A - q.C)[2])
    reach = stroke.robot_reach(plan) if has_chain(plan) else None
    chain = robot_config(plan)[1] if reach is not None else None
    R_load, p_load = sc.poses[load]
    R_lever, p_lever = sc.poses[lever]
    com0 = sc.W1(load, sc.bodies[load].com_O)
    frames, config, phi = [], None, 0.0
    M, t = np.eye(3), np.zeros(3)
    pushing = True
    for (theta, force), turn in zip(st["samples"], turns):
        if turn is not None:
            phi, M, t = turn["turn_rad"], turn["M"], turn["t"]
        RL, pL = turned(R_load, p_load, q.e_P, q.P, theta)
        # The lever's motion from rest (about the fulcrum edge, then about the far edge of
        # the fulcrum's face if it comes down on it).
        RV, pV = M @ R_lever, M @ p_lever + t
        hand = M @ q.H + t
        # The robot's part ends at the last step that needs a push (``stroke.run``); after
        # it the load goes over by itself and the hand stays where it was.
        pushing = pushing and any(f > 0 for _, f in st["samples"][len(frames):])
        if reach is not None and pushing and force > 0:
            _, _, config = reach(hand, q.u, float(force))
        frames.append({
            "tilt_rad": float(theta), "turn_rad": float(phi), "hand_force_N": float(force),
            "pushing": bool(pushing),
            "poses": {load: pose7(RL, pL), lever: pose7(RV, pV)},
            "hand": rounded(hand), "com": rounded(q.P + stroke.rot(q.e_P, theta) @ (com0 - q.P)),
            "contact": None if turn is None else rounded(turn["contact_W"]),
            "contact_kind": None if turn is None else turn["kind"],
            "robot": None if config is None else capsules(chain, *config)})
    return {"load": load, "lever": lever, "tilt_needed_rad": float(st["tilt_needed_rad"]),
            "complete": bool(st["complete"]), "failure": st.get("failure"),
            "max_force_N": float(mech["max_hand_force_N"]),
            "pivot": rounded(q.P), "pivot_axis": rounded(q.e_P),
            "fulcrum_edge_point": rounded(q.C), "fulcrum_edge_axis": rounded(e_C),
            "frames": frames}
