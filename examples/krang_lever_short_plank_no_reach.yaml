# No design because of reach: a 20 kg load that a 0.5 m plank on a 0.1 m brick can overturn
# mechanically (well under 300 N), but the plank's effort end then lies below 0.35 m and within
# 0.5 m of the load: Krang, whose braked arm holds the hand about 0.5 m above the ground and
# 0.44 m ahead of its wheel axis, cannot bring its hand down there without its body, wheels or
# arm running into the load or the lever.
smplan: 1
name: krang-lever-short-plank-no-reach
domain: lever
robot: krang
expect: infeasible
objects:
  - name: load
    shape: box
    size: [0.5, 0.5, 0.8]
    mass: 20
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.4]}
    lift: [-0.25, 0.0, -0.35]
  - {name: brick, shape: box, size: [0.2, 0.2, 0.1], mass: 3}
  - {name: plank, from: lumber_2x4, size: [0.5, 0.089, 0.038], mass: 2}
goal:
  overturn: load
