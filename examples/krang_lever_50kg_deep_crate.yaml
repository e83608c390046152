# The 50 kg example with a crate 0.5 m deep instead of 0.45 m: it tips only after 32° (atan
# 0.5 / 0.8). Set low enough for Krang to reach, the lever turns further than the angle it
# makes with the cinder block's top face, comes down on that face and turns on about its far
# edge, 0.2-0.44 m nearer the hand: the push jumps there (to 140-180 N with the hand 25 cm
# off the floor) and Krang, balancing on its wheels, cannot lean into it (the re-check's
# robot misses the hand point by 2-3 cm; a pose search over 30 distinct lift-off designs of
# the closest role assignment found none it can balance). Set steep on a block on its end,
# the lever's effort end is above Krang's reach. No design found, and nothing proves there
# is none: exit 12. (Until the stroke followed the lever onto the block's face, the planner
# "solved" this with a lever passing through the block; MuJoCo tipped that design, but a
# 60 kg version of it stalled at 0.41 of 0.56 rad.)
smplan: 1
name: krang-lever-50kg-deep-crate
domain: lever
robot: krang
seed: 0
expect: incomplete
world: {gravity: 9.81, friction: 0.6}
objects:
  - name: load
    shape: box
    size: [0.5, 0.5, 0.8]
    mass: 50
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.4], rpy: [0, 0, 0]}
    lift: [-0.25, 0.0, -0.3]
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
