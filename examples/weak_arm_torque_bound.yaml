# No design because of joint torque: the pedestal-arm example's scene with a 45 kg load,
# worked by an arm with hobby-servo joints (examples/robots/weak_arm.yaml: 2 N·m). (It was
# 60 kg: there the lever's designs need the push again after the load has gone on by itself,
# just before the lever comes down on the block's face; the design stage refuses those since
# 71b4f71, so torque no longer came into it.) Every
# design that works mechanically needs a hand force well inside the 150 N limit, but the arm
# must hold the hand at least ~0.2 m out from its pedestal, and τ = Jᵀ f then exceeds what its
# joints can give; the other role assignments fail on the lever's own mechanics. No design
# is found, but it is not proven: the lever's mechanics are refuted by a bound for some role
# assignments, while the ones that fail on torque fail only in their restarts (smplan has no
# certificate for a robot's joint torques yet), so the answer is "incomplete" (exit 12).
smplan: 1
name: weak-arm-torque-bound
domain: lever
robot: robots/weak_arm.yaml
expect: incomplete
objects:
  - name: load
    shape: box
    size: [0.4, 0.4, 0.6]
    mass: 45
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.3]}
    lift: [-0.2, 0.0, -0.2]
    lift_depth: 0.12
  - {name: block1, from: cinder_block}
  - {name: plank, from: lumber_2x4, size: [2.5, 0.089, 0.038], mass: 10}
goal:
  overturn: load
