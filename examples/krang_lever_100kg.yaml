# The seed's experiment (002 §3–4): Golem Krang overturns a 100 kg load with a lever, choosing
# from two 15 kg cinder blocks and two 10 kg planks (1.7 m and 2.5 m), pushing with at most
# 300 N.
#
# The load: a 0.4 x 0.5 x 0.9 m box, twice the 50 kg example's mass in a slimmer, taller box
# (its weight's moment about the pivot is 1.6x the 50 kg one's, not 2x: with the whole stroke
# checked and the tip's full friction, the 50 kg box's shape at 100 kg needed a peak push above
# Krang's 300 N with these objects). A slot 10 cm high and 12 cm deep runs under its -x side;
# the lift point is its front top edge. Cinder block 1 stands on its end, so a fulcrum lying
# down is reoriented (the design lays it on its broad face).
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
    size: [0.4, 0.5, 0.9]
    mass: 100
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.45], rpy: [0, 0, 0]}
    lift: [-0.2, 0.0, -0.35]
    lift_depth: 0.12
  # block1 stands on its end (0.44 m high): the executor must overturn it onto its base face.
  - {name: block1, from: cinder_block, pose: {xyz: [0.5, 1.5, 0.22], rpy: [0, 1.5708, 0]}}
  - {name: block2, from: cinder_block, pose: {xyz: [1.0, 1.5, 0.1]}}
  - {name: plank_short, from: lumber_2x4, size: [1.7, 0.089, 0.038], mass: 10,
     pose: {xyz: [0.0, -1.5, 0.019]}}
  - {name: plank_long, from: lumber_2x4, size: [2.5, 0.089, 0.038], mass: 10,
     pose: {xyz: [0.0, -2.0, 0.019]}}
goal:
  overturn: load
  max_hand_force: 300
