# Golem Krang (DESIGN §6; seed 002 §2.2, §3), written from its public numbers: a two-wheeled
# balancing base (wheel radius 0.264 m, wheels 0.715 m apart), a waist (pitch, 0-2.7 rad,
# positive bends forward), a torso yaw (±0.8 rad) and two 7-DOF Schunk arms. The push is made
# with the right arm braked in the `push` posture while the wheels, lean, waist and torso place
# the hand, as in the seed's experiments; the left arm is braked at its side. About 145 kg.
smplan_robot: 1
name: krang
description: Golem Krang, two-wheeled humanoid pushing with waist and wheels, arms braked
# The seed's experiments limit the force Krang applies to the environment to 300 N.
max_hand_force: 300
# How far off it places the fulcrum and the lever (a problem's `tolerance` defaults): the
# seed localises objects with its RGBD camera and corrects the lever by conformant moves (the
# wheels run flush against it; pushed horizontally against the load, then let slide on the
# fulcrum into it), but states no figure. These are our assumption, a few centimetres and
# three degrees, not a measurement.
placement: {position: 0.02, yaw: 0.05}
kinematics:
  base:
    type: balancing
    wheel_radius: 0.264
    footprint: 0.54           # front to back while balancing
    max_lean: 0.5             # how far the body may pitch about the wheel axis to balance (rad)
    link:                     # frame on the wheel axis, x forward, z up
      name: wheels
      mass: 65                # wheels, motors, batteries
      com: [0, 0, 0.05]
      capsule: {from: [0, -0.3575, 0], to: [0, 0.3575, 0], radius: 0.264}
      touches_ground: true
    fixed:
      - link: {name: lower_body, mass: 25, com: [0, 0, 0.25],
               capsule: {from: [0, 0, 0.1], to: [0, 0, 0.5074], radius: 0.15}}
  joints:
    - {name: waist, origin: {xyz: [0, 0, 0.5074]}, axis: [0, 1, 0], limits: [0.0, 2.7],
       torque: 432, link: {name: spine, mass: 10, com: [0, 0, 0.05],
                           capsule: {from: [0, 0, 0], to: [0, 0, 0.1098], radius: 0.15}}}
    - name: torso
      origin: {xyz: [0, 0, 0.1098]}
      axis: [0, 0, 1]
      limits: [-0.8, 0.8]
      torque: 216
      link: {name: torso, mass: 20, com: [0, 0, 0.35],
             capsule: {from: [0, 0, 0.05], to: [0, 0, 0.6694], radius: 0.17}}
      fixed:                  # the left arm, braked hanging at the torso's side
        - origin: {xyz: [0, 0.2823, 0.6694]}
          link: {name: left_arm, mass: 12.5, com: [0, 0, -0.5],
                 capsule: {from: [0, 0, 0], to: [0.15, 0, -1.0], radius: 0.08}}
    # The right arm: segments 0.2856, 0.3278, 0.2763, 0.2220 m and 0.175 m to the gripper
    # centre; pointing down (-z) at zero; rotary joints turn about the arm, bending joints
    # about y. Nominal torques per DESIGN §6.
    - {name: RJ1, arm: true, origin: {xyz: [0, -0.2823, 0.6694]}, axis: [0, 0, 1],
       limits: [-4.71, 4.71], torque: 216, link: {name: shoulder, mass: 0}}
    - {name: RJ2, arm: true, axis: [0, 1, 0], limits: [-2.09, 2.09], torque: 216,
       link: {name: upper_arm, mass: 4, com: [0, 0, -0.14],
              capsule: {from: [0, 0, 0], to: [0, 0, -0.2856], radius: 0.06}}}
    - {name: RJ3, arm: true, origin: {xyz: [0, 0, -0.2856]}, axis: [0, 0, 1],
       limits: [-4.71, 4.71], torque: 81.5, link: {name: elbow, mass: 0}}
    - {name: RJ4, arm: true, axis: [0, 1, 0], limits: [-2.09, 2.09], torque: 81.5,
       link: {name: forearm, mass: 3.5, com: [0, 0, -0.16],
              capsule: {from: [0, 0, 0], to: [0, 0, -0.3278], radius: 0.055}}}
    - {name: RJ5, arm: true, origin: {xyz: [0, 0, -0.3278]}, axis: [0, 0, 1],
       limits: [-4.71, 4.71], torque: 20.7, link: {name: wrist_roll, mass: 0}}
    - {name: RJ6, arm: true, axis: [0, 1, 0], limits: [-2.09, 2.09], torque: 20.7,
       link: {name: wrist, mass: 2.5, com: [0, 0, -0.14],
              capsule: {from: [0, 0, 0], to: [0, 0, -0.2763], radius: 0.05}}}
    - {name: RJ7, arm: true, origin: {xyz: [0, 0, -0.2763]}, axis: [0, 0, 1],
       limits: [-4.71, 4.71], torque: 4.5,
       link: {name: gripper, mass: 2.5, com: [0, 0, -0.2],
              capsule: {from: [0, 0, -0.05], to: [0, 0, -0.367], radius: 0.045},
              touches_tool: true}}
  hand: [0, 0, -0.397]        # gripper centre in the last link's frame (0.2220 + 0.175 m)
  arm: {mode: braked, posture: push}
  home: {waist: 0.2, torso: 0.0}   # the stance the push posture was made for
  postures:
    # At a waist angle of 0.2 rad: upper arm forward and level, forearm, wrist and gripper
    # hanging vertical to the hand. A vertical push reaction then passes through the elbow and
    # wrist joints (nominal 81.5, 20.7, 4.5 N·m) and loads the shoulder (216 N·m) through the
    # 0.29 m upper arm: about 86 N·m at 300 N. The hand sits about 0.44 m ahead of the wheel
    # axis and 0.53 m above the ground; waist and lean move it from there.
    push: {RJ1: 0.0, RJ2: -1.7708, RJ3: 0.0, RJ4: 1.5708, RJ5: 0.0, RJ6: 0.0, RJ7: 0.0}
# What the executor checks its steps against (seed 001's primitives, seed 000's carry).
manipulation:
  arms: 2
  arm_spacing: 0.5646          # between the arm bases (m): 2 x 0.2823
  max_grip_force: 200          # per gripper (N), Schunk parallel gripper class
  grip_friction: 0.6           # gripper pad on wood or concrete
  max_arm_load: 150            # vertical load one braked arm may carry (N)
  max_push_force: 300          # pushing on an object to overturn or slide it (N)
