# The kinematics backend is not Krang-specific: the same 7-DOF arm on a 0.8 m pedestal (free
# joints, 150 N hand limit) overturns a 30 kg box with a 2.5 m plank on a cinder block.
smplan: 1
name: pedestal-arm-lever-30kg
domain: lever
robot: pedestal_arm
expect: solved
objects:
  - name: load
    shape: box
    size: [0.4, 0.4, 0.6]
    mass: 30
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.3]}
    lift: [-0.2, 0.0, -0.2]
    lift_depth: 0.12
  - {name: block1, from: cinder_block}
  - {name: plank, from: lumber_2x4, size: [2.5, 0.089, 0.038], mass: 10}
goal:
  overturn: load
