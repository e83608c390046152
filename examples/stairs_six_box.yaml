# Six identical crates (0.6 x 0.5 x 0.3 m, 10 kg) make stairs up to a sill 1.0 m high in a wall
# at x = 2.5 m. With rises of at most 0.32 m and treads of 0.35 m, a crate only serves lying
# flat, so the stairs needs columns of three, two and one crate: all six.
smplan: 1
name: stairs-six-box
domain: stairs
seed: 0
expect: solved
objects:
  - name: wall
    shape: box
    size: [0.3, 3.0, 2.5]
    mass: 2000
    fixed: true
    pose: {xyz: [2.65, 0.0, 1.25]}
  - {name: crate1, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [-1.0, 1.5, 0.15]}}
  - {name: crate2, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [-0.2, 1.5, 0.15]}}
  - {name: crate3, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [0.6, 1.5, 0.15]}}
  - {name: crate4, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [-1.0, 2.3, 0.15]}}
  - {name: crate5, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [-0.2, 2.3, 0.15]}}
  - {name: crate6, shape: box, size: [0.6, 0.5, 0.3], mass: 10, pose: {xyz: [0.6, 2.3, 0.15]}}
goal:
  reach: {height: 1.0, at: {x: 2.5}}
  max_rise: 0.32
  min_tread: 0.35
  min_width: 0.4
