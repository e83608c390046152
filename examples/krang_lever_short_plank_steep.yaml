# A short lever, set steep: a slim 20 kg load (0.3 m deep, so it tips after 21°), a 0.7 m
# plank and a 0.1 m brick. Krang's braked arm holds its hand about 0.5 m up and 0.44 m ahead
# of its wheel axis; lying low, the plank's effort end is out of its reach. Set steep across
# the brick (about 34°), the plank's end rises to where Krang can push it, turned sideways
# to the lever with its torso, and the load tips with under 100 N (simulated: 90 N).
# This file used to be "no reach, proven infeasible": the planner of that time ran out of
# restarts on every role assignment and called that a proof. A failed restart proves
# nothing (exit 12); this design is why.
smplan: 1
name: krang-lever-short-plank-steep
domain: lever
robot: krang
expect: solved
objects:
  - name: load
    shape: box
    size: [0.3, 0.5, 0.8]
    mass: 20
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.4]}
    lift: [-0.15, 0.0, -0.3]
    lift_depth: 0.1
  - {name: brick, shape: box, size: [0.2, 0.2, 0.1], mass: 3}
  - {name: plank, from: lumber_2x4, size: [0.7, 0.089, 0.038], mass: 2}
goal:
  overturn: load
