# A plank bridge over a 1.5 m gap between two loading docks 0.9 m high, from a 1.2 m and a
# 2.0 m plank (2x6 lumber, 0.14 x 0.05 m). Longest plank first: the 2.0 m one lies flat across,
# 0.25 m on each dock (one linear program; the short one could not span it at all).
smplan: 1
name: bridge-gap
domain: bridge
seed: 0
expect: solved
objects:
  - {name: dock_a, shape: box, size: [1.0, 2.0, 0.9], mass: 5000, fixed: true,
     pose: {xyz: [0.0, 0.0, 0.45]}}
  - {name: dock_b, shape: box, size: [1.0, 2.0, 0.9], mass: 5000, fixed: true,
     pose: {xyz: [2.5, 0.0, 0.45]}}
  - {name: plank_short, shape: box, size: [1.2, 0.14, 0.05], mass: 4, pose: {xyz: [0, 2, 0.025]}}
  - {name: plank_long, shape: box, size: [2.0, 0.14, 0.05], mass: 7, pose: {xyz: [0, 3, 0.025]}}
goal:
  span: {from: dock_a, to: dock_b}
  min_overlap: 0.15
