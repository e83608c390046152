# No design: a 2.2 m gap between two docks and planks of 1.2 m and 2.0 m. Neither plank can
# rest 0.15 m on each dock, and there are no boxes to build out from the docks: the search
# proves it from the lengths alone (a failing constant, no solve), for the level and the
# sloped bridge alike.
smplan: 1
name: bridge-too-wide-no-design
domain: bridge
seed: 0
expect: infeasible
objects:
  - {name: dock_a, shape: box, size: [1.0, 2.0, 0.9], mass: 5000, fixed: true,
     pose: {xyz: [0.0, 0.0, 0.45]}}
  - {name: dock_b, shape: box, size: [1.0, 2.0, 0.9], mass: 5000, fixed: true,
     pose: {xyz: [3.2, 0.0, 0.45]}}
  - {name: plank_short, shape: box, size: [1.2, 0.14, 0.05], mass: 4, pose: {xyz: [0, 2, 0.025]}}
  - {name: plank_long, shape: box, size: [2.0, 0.14, 0.05], mass: 7, pose: {xyz: [0, 3, 0.025]}}
goal:
  span: {from: dock_a, to: dock_b}
  min_overlap: 0.15
