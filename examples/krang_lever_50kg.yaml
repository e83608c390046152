# The seed's experiment (002 §3–4): Golem Krang overturns a 50 kg load with a lever, choosing
# from two 15 kg cinder blocks and two 10 kg planks (1.7 m and 2.5 m), pushing with at most
# 300 N.
#
# The load: a 0.45 x 0.5 x 0.8 m box (the seed gives its mass, not its size). It stands on a
# foot that leaves a slot under its -x side: 10 cm high, 15 cm deep, across the whole face (a
# crate on runners). The lift point is the slot's front top edge: the lever's tip goes in
# under it and lifts there, and later, as the load tilts more than the lever, on the slot's
# ceiling (planner/stroke.py). The load pivots about its far bottom edge (+x) and tips away
# from the robot. A crate 5 cm deeper tips only after 32° rather than 29°, and then the lever
# comes down on the block's top face before the end and turns about its far edge, where Krang
# cannot push hard enough that low: krang_lever_50kg_deep_crate.yaml.
smplan: 1
name: krang-lever-50kg
domain: lever
robot: krang
seed: 0
expect: solved
world: {gravity: 9.81, friction: 0.6}
objects:
  - name: load
    shape: box
    size: [0.45, 0.5, 0.8]
    mass: 50
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.4], rpy: [0, 0, 0]}
    lift: [-0.225, 0.0, -0.3]
    lift_depth: 0.15
  - {name: block1, from: cinder_block, pose: {xyz: [0.5, 1.5, 0.1]}}
  - {name: block2, from: cinder_block, pose: {xyz: [1.0, 1.5, 0.1]}}
  - {name: plank_short, from: lumber_2x4, size: [1.7, 0.089, 0.038], mass: 10,
     pose: {xyz: [0.0, -1.5, 0.019]}}
  - {name: plank_long, from: lumber_2x4, size: [2.5, 0.089, 0.038], mass: 10,
     pose: {xyz: [0.0, -2.0, 0.019]}}
goal:
  overturn: load
  max_hand_force: 300
