# No design: three crates (0.6 x 0.5 x 0.3 m) cannot make stairs to a 2.2 m sill. Even stacked
# all together, each stood on end, they reach 1.8 m, and the top step must be within 0.32 m
# of the sill: the search proves it from the heights alone (no solve: a failing constant).
smplan: 1
name: stairs-too-high-no-design
domain: stairs
seed: 0
expect: infeasible
objects:
  - name: wall
    shape: box
    size: [0.3, 3.0, 3.0]
    mass: 2000
    fixed: true
    pose: {xyz: [2.15, 0.0, 1.5]}
  - {name: crate_a, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [0.0, 1.5, 0.15]}}
  - {name: crate_b, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [0.8, 1.5, 0.15]}}
  - {name: crate_c, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [1.6, 1.5, 0.15]}}
goal:
  reach: {height: 2.2, at: {x: 2.0}}
  max_rise: 0.32
