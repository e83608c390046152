# The seed's experiment (002 §3–4): Golem Krang overturns a 100 kg load with a lever, choosing
# from two 15 kg cinder blocks and two 10 kg planks (1.7 m and 2.5 m), pushing with at most
# 300 N.
#
# The load: the same 0.5 x 0.5 x 0.8 m box as the 50 kg example, filled twice as heavy, so the
# two examples differ only in the force needed (as the seed's two loads did). Its lift point is a slot at the foot of its -x face, 5 cm up, centred:
# low enough that the lever's tip gets under the load's centre of mass with a short load arm,
# high enough above the ground to get a 2x4's tip beneath it. The load then pivots about its
# far bottom edge (+x) and tips away from the robot.
smplan: 1
name: krang-lever-100kg
domain: lever
robot: krang
seed: 0
expect: solved
world: {gravity: 9.81, friction: 0.6}
objects:
  - name: load
    shape: box
    size: [0.5, 0.5, 0.8]
    mass: 100
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.4], rpy: [0, 0, 0]}
    lift: [-0.25, 0.0, -0.35]
  # block1 lies on its side (0.22 m high): the executor must overturn it onto its base face.
  - {name: block1, from: cinder_block, pose: {xyz: [0.5, 1.5, 0.11], rpy: [1.5708, 0, 0]}}
  - {name: block2, from: cinder_block, pose: {xyz: [1.0, 1.5, 0.1]}}
  - {name: plank_short, from: lumber_2x4, size: [1.7, 0.089, 0.038], mass: 10,
     pose: {xyz: [0.0, -1.5, 0.019]}}
  - {name: plank_long, from: lumber_2x4, size: [2.5, 0.089, 0.038], mass: 10,
     pose: {xyz: [0.0, -2.0, 0.019]}}
goal:
  overturn: load
  max_hand_force: 300
