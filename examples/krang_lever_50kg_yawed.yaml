# A load nobody lined up with the axes: the 50 kg example's crate turned 0.5 rad and away
# from the origin, its slot under the side facing the robot. Nothing in the planner assumes
# a load along x: the lever is placed square to the lift face wherever it faces.
smplan: 1
name: krang-lever-50kg-yawed
domain: lever
robot: krang
seed: 0
expect: solved
world: {gravity: 9.81, friction: 0.6}
objects:
  - name: load
    shape: box
    size: [0.45, 0.5, 0.8]
    mass: 50
    fixed: true
    pose: {xyz: [3.5, 1.8, 0.4], rpy: [0, 0, 0.5]}
    lift: [-0.225, 0.0, -0.3]
    lift_depth: 0.15
  - {name: block1, from: cinder_block, pose: {xyz: [0.5, 1.5, 0.1]}}
  - {name: block2, from: cinder_block, pose: {xyz: [1.0, 1.5, 0.1]}}
  - {name: plank_short, from: lumber_2x4, size: [1.7, 0.089, 0.038], mass: 10,
     pose: {xyz: [0.0, -1.5, 0.019]}}
  - {name: plank_long, from: lumber_2x4, size: [2.5, 0.089, 0.038], mass: 10,
     pose: {xyz: [0.0, -2.0, 0.019]}}
goal:
  overturn: load
  max_hand_force: 300
