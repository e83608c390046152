# The lever sweep's stand-in robot (benchmarks/lever_sweep.py): the pedestal arm with ten
# times its joint torques and a 1.5 kN hand, so that its limits never decide a design and the
# sweep measures the lever mechanics against the simulator, not the robot.
smplan_robot: 1
name: strong_arm
description: the pedestal arm, 10x torques, 1.5 kN hand (sweep only)
max_hand_force: 1500
kinematics:
  base:
    type: fixed
    link: {name: pedestal, mass: 40, com: [0, 0, 0.4],
           capsule: {from: [0, 0, 0.1], to: [0, 0, 0.8], radius: 0.12}, touches_ground: true}
  joints:
    # Mounted pointing up: the arm's -z (its zero direction) turned to +z.
    - {name: J1, origin: {xyz: [0, 0, 0.8], rpy: [3.14159265358979, 0, 0]}, axis: [0, 0, 1],
       limits: [-4.71, 4.71], torque: 2160, link: {name: shoulder, mass: 0}}
    - {name: J2, axis: [0, 1, 0], limits: [-2.09, 2.09], torque: 2160,
       link: {name: upper_arm, mass: 4, com: [0, 0, -0.14],
              capsule: {from: [0, 0, -0.05], to: [0, 0, -0.2856], radius: 0.06}}}
    - {name: J3, origin: {xyz: [0, 0, -0.2856]}, axis: [0, 0, 1], limits: [-4.71, 4.71],
       torque: 815, link: {name: elbow, mass: 0}}
    - {name: J4, axis: [0, 1, 0], limits: [-2.09, 2.09], torque: 815,
       link: {name: forearm, mass: 3.5, com: [0, 0, -0.16],
              capsule: {from: [0, 0, 0], to: [0, 0, -0.3278], radius: 0.055}}}
    - {name: J5, origin: {xyz: [0, 0, -0.3278]}, axis: [0, 0, 1], limits: [-4.71, 4.71],
       torque: 207, link: {name: wrist_roll, mass: 0}}
    - {name: J6, axis: [0, 1, 0], limits: [-2.09, 2.09], torque: 207,
       link: {name: wrist, mass: 2.5, com: [0, 0, -0.14],
              capsule: {from: [0, 0, 0], to: [0, 0, -0.2763], radius: 0.05}}}
    - {name: J7, origin: {xyz: [0, 0, -0.2763]}, axis: [0, 0, 1], limits: [-4.71, 4.71],
       torque: 45, link: {name: gripper, mass: 2.5, com: [0, 0, -0.2],
                           capsule: {from: [0, 0, -0.05], to: [0, 0, -0.367], radius: 0.045},
                           touches_tool: true}}
  hand: [0, 0, -0.397]
  arm: {mode: free}
  # Upper arm forward, forearm down: the hand about 0.55 m out from the pedestal, 0.75 m up.
  home: {J1: 0.0, J2: 1.2, J3: 0.0, J4: 1.6, J5: 0.0, J6: 0.3, J7: 0.0}
manipulation:
  arms: 1
  arm_spacing: 0.0
  max_grip_force: 1500
  grip_friction: 0.6
  max_arm_load: 1500
  max_push_force: 1500
