# The seed's stairs (002 §2.1): a two-step stairs for rough-terrain vehicles up to a window
# sill 0.8 m high in a wall at x = 2.0 m, from three wooden crates 0.6 x 0.5 x 0.3 m. A vehicle
# needs treads 0.35 m deep and a 0.4 m lane, so a crate only serves lying flat (on a side or on
# end its footprint is 0.3 m in one direction); with rises of at most 0.32 m, the design is the
# seed's: one crate as the first step, two stacked as the second.
smplan: 1
name: stairs-two-step-window
domain: stairs
robot: krang               # builds it: the executor lists lift, carry and place per crate
seed: 0
expect: solved
world: {gravity: 9.81, friction: 0.6}
objects:
  - name: wall
    shape: box
    size: [0.3, 3.0, 2.5]
    mass: 2000
    fixed: true
    pose: {xyz: [2.15, 0.0, 1.25]}
  - {name: crate_a, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [0.0, 1.5, 0.15]}}
  - {name: crate_b, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [0.8, 1.5, 0.15]}}
  - {name: crate_c, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [1.6, 1.5, 0.15]}}
goal:
  reach: {height: 0.8, at: {x: 2.0}}
  max_rise: 0.32
  min_tread: 0.35
  min_width: 0.4
  tolerance: 0.02
