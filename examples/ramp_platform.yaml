# A plank ramp onto a platform 0.5 m high whose front edge is at x = 2.0 m, for a vehicle that
# climbs at most 0.3 rad (17 degrees), from a 1.2 m and a 2.4 m plank (2x10 lumber,
# 0.235 x 0.038 m). Longest plank first: the 2.4 m one leans from the ground onto the edge (the
# 1.2 m one could not reach 0.5 m at that slope with 0.15 m over the edge).
smplan: 1
name: ramp-platform
domain: ramp
seed: 0
expect: solved
objects:
  - {name: platform, shape: box, size: [1.5, 2.0, 0.5], mass: 3000, fixed: true,
     pose: {xyz: [2.75, 0.0, 0.25]}}
  - {name: plank_short, shape: box, size: [1.2, 0.235, 0.038], mass: 5,
     pose: {xyz: [0, 2, 0.019]}}
  - {name: plank_long, shape: box, size: [2.4, 0.235, 0.038], mass: 10,
     pose: {xyz: [0, 3, 0.019]}}
goal:
  reach: {height: 0.5, at: {x: 2.0}}
  max_slope: 0.3
  min_overlap: 0.15
