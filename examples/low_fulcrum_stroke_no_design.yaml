# No design because of the stroke: a wide, low 30 kg chest must tilt by 58° before it goes over
# (its centre of mass is 0.4 m in from the pivot and only 0.25 m up), so the lever's tip must
# rise about 0.6 m. The only fulcrums are low (a 10 cm paving slab, a 6 cm board), and the
# push that starts the tilt is easy: the initial-moment check alone accepts designs with a
# hand force well under the limit. But on a fulcrum that low the lever's effort end reaches
# the ground long before the chest tips; `smplan explain` names `lever_stroke` for every one.
# The pedestal arm pushes, so that its reach near the ground is not what binds.
smplan: 1
name: low-fulcrum-stroke-no-design
domain: lever
robot: pedestal_arm
expect: infeasible
objects:
  - name: chest
    shape: box
    size: [0.8, 0.5, 0.5]
    mass: 30
    fixed: true
    pose: {xyz: [2.0, 0.0, 0.25]}
    lift: [-0.4, 0.0, -0.15]
    lift_depth: 0.2
  - {name: slab, shape: box, size: [0.4, 0.4, 0.1], mass: 12}
  - {name: board, shape: box, size: [0.6, 0.3, 0.06], mass: 4}
  - {name: plank, from: lumber_2x4, size: [2.5, 0.089, 0.038], mass: 10}
goal:
  overturn: chest
