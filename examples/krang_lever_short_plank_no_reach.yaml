# No design because of reach: a slim 20 kg load (0.3 m deep, so it tips after 21°) that a
# 0.7 m plank on a 0.1 m brick can start to lift well under 300 N. But the plank's effort end
# then lies low and within 0.7 m of the load: Krang, whose braked arm holds the hand about
# 0.5 m above the ground and 0.44 m ahead of its wheel axis, cannot bring its hand down
# there, balanced, without its body, wheels or arm running into the load or the lever; the
# few placements it can reach fail over the whole stroke (the brick tips or the lever slides
# on it).
smplan: 1
name: krang-lever-short-plank-no-reach
domain: lever
robot: krang
expect: infeasible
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
