# A ramp up to a window sill 0.9 m high in a wall at x = 2.0 m, with nothing under the sill to
# lean a plank on: two crates (0.6 x 0.5 x 0.45 m) stacked against the wall make a landing at
# the sill's height, and a 2.4 m plank leans from the ground onto the stack's front top edge,
# at most 0.45 rad steep.
smplan: 1
name: ramp-raised-window
domain: ramp
seed: 0
expect: solved
objects:
  - {name: wall, shape: box, size: [0.3, 3.0, 2.5], mass: 2000, fixed: true,
     pose: {xyz: [2.15, 0.0, 1.25]}}
  - {name: crate_a, shape: box, size: [0.6, 0.5, 0.45], mass: 12, pose: {xyz: [0.0, 1.5, 0.225]}}
  - {name: crate_b, shape: box, size: [0.6, 0.5, 0.45], mass: 12, pose: {xyz: [0.8, 1.5, 0.225]}}
  - {name: plank, shape: box, size: [2.4, 0.235, 0.038], mass: 10, pose: {xyz: [0, 3, 0.019]}}
goal:
  reach: {height: 0.9, at: {x: 2.0}}
  max_slope: 0.45
  min_overlap: 0.15
