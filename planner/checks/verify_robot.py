"""Re-checking the robot's push pose from the plan's numbers: forward kinematics in numpy, the
hand Jacobian by central differences (never CasADi's), balance, torques, and exact capsule
clearance with FCL (the solver used spheres and face planes)."""
from __future__ import annotations

import numpy as np

from ..core.geometry import R_align
from ..physics.collision import capsule_object, collision_object, signed_distance
from ..robots import robot_config
from ..robots.kinematics import centre_of_mass, frames, hand_point, hand_jacobian
from .scene import Check


def capsules_W(chain, base, lean, q):
    """(link, fcl object, lowest z) for every capsule, posed in the world."""
    links, fixed = frames(chain, base, lean, np.asarray(q, float))
    out = []
    for link, R, p in links + fixed:
        c = link.capsule
        if c is None:
            continue
        a, b = p + R @ c.p0, p + R @ c.p1
        axis = b - a
        length = float(np.linalg.norm(axis))
        Rc = R_align(np.array([0, 0, 1.0]), axis / length) if length > 0 else np.eye(3)
        out.append((link, capsule_object(a, b, c.radius, Rc),
                    float(min(a[2], b[2]) - c.radius)))
    return out


def verify_reachable(sc, args, label):
    t = sc.tol
    plan = sc.plan
    robot, chain, base, lean, q = robot_config(plan)
    mech = plan["mechanics"]
    H = np.array(mech["hand_point"])
    F = float(mech["hand_force_N"])
    u = np.array(mech["push_direction"])
    f = -F * u
    out = []
    p_hand = hand_point(chain, base, lean, np.asarray(q, float))
    out.append(Check(f"{label}: reach: hand at the push point (m)",
                     float(np.linalg.norm(p_hand - H)), "<=", 0.0, t.contact_m))
    for j, v in zip(chain.joints, q):
        if j.braked:
            out.append(Check(f"{label}: reach: {j.name} braked at its posture (rad)",
                             abs(v - j.lower), "<=", 0.0, 1e-6))
        else:
            out.append(Check(f"{label}: reach: {j.name} above its lower limit (rad)", v, ">=",
                             j.lower, t.check_slack))
            out.append(Check(f"{label}: reach: {j.name} below its upper limit (rad)", v, "<=",
                             j.upper, t.check_slack))
    J = hand_jacobian(chain, base, lean, q)
    tau = J.T @ f
    stated = plan["robot"]["joint_torques_Nm"]
    for j, tj in zip(chain.joints, tau):
        out.append(Check(f"{label}: torque: |{j.name}| within nominal (N·m)", abs(float(tj)),
                         "<=", j.torque_Nm, 1e-3 * j.torque_Nm))
        out.append(Check(f"{label}: torque: {j.name} as the plan states (N·m)", float(tj), "==",
                         float(stated[j.name]), 1e-3 * j.torque_Nm))
    if chain.base.kind == "balancing":
        yaw = base[2]
        left = np.array([-np.sin(yaw), np.cos(yaw), 0.0])
        axis_pt = np.array([base[0], base[1], chain.base.axis_height_m])
        com = centre_of_mass(chain, base, lean, np.asarray(q, float))
        M, g = chain.mass_kg, sc.g
        moment = (np.cross(com - axis_pt, [0.0, 0.0, -M * g]) @ left
                  + np.cross(p_hand - axis_pt, f) @ left)
        out.append(Check(f"{label}: balance: moment about the wheel axis (N·m)", float(moment),
                         "==", 0.0, 1e-3 * M * g))
        out.append(Check(f"{label}: balance: lean within its limit (rad)", abs(lean), "<=",
                         chain.base.max_lean_rad, t.check_slack))
        fwd = np.array([np.cos(yaw), np.sin(yaw), 0.0])
        ahead = float((p_hand - axis_pt) @ fwd)
        out.append(Check(f"{label}: balance: centre of mass on the hand's side of the axis "
                         "(m, signed)", float((com - axis_pt) @ fwd) * np.sign(ahead), ">=",
                         0.0, 1e-6))
    lever = args["lever"]
    objs = {n: collision_object(sc.bodies[n], *sc.poses[n], sc.slots.get(n))
            for n in sorted(sc.poses)}
    worst_obj, worst_ground = np.inf, np.inf
    for link, cap, zmin in capsules_W(chain, base, lean, q):
        if not link.touches_ground:
            worst_ground = min(worst_ground, zmin)
        for name, o in objs.items():
            if link.touches_tool and name == lever:
                continue
            worst_obj = min(worst_obj, signed_distance(cap, o))
    out.append(Check(f"{label}: collision: robot clear of every object (m)", worst_obj, ">=",
                     0.0, t.penetration_m))
    out.append(Check(f"{label}: collision: robot above the ground (m)", worst_ground, ">=", 0.0,
                     t.penetration_m))
    return out
