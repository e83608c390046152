# A problem with no design: the seed's scene with a 500 kg load (a 0.5 x 0.5 x 0.8 m box,
# 1.25 t/m3). With a 2x4 at most 2.5 m long and a fulcrum at most 0.44 m high, the tip force
# needed to lift the load's near edge is about 2.5 kN; wherever the fulcrum stands, either the
# hand force exceeds Krang's 300 N, or the push's reaction slides the 15 kg cinder block
# (friction 0.6) or the lever on it, or the lever placed for the lift-off leaves the slot
# before the tip-over. `smplan explain` lists each assignment and what bound it. (At 400 kg,
# once the tip's friction is limited by what the load's ground can hold, a lift-off within
# 300 N exists and the example lost its proof: no design found, exit 12.)
smplan: 1
name: krang-lever-500kg-no-design
domain: lever
robot: krang
seed: 0
expect: infeasible
world: {gravity: 9.81, friction: 0.6}
objects:
  - name: load
    shape: box
    size: [0.5, 0.5, 0.8]
    mass: 500
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.4], rpy: [0, 0, 0]}
    lift: [-0.25, 0.0, -0.3]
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
