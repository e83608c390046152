# Catalog coverage: a 40 kg crate overturned with a lever on either a triangular prism or the
# shipped hexagonal-log mesh, with one 2x4 from the catalog at its default 2.4 m length.
smplan: 1
name: prism-or-log-lever-40kg
domain: lever
robot: krang
expect: solved
objects:
  - name: crate
    shape: box
    size: [0.5, 0.4, 0.7]
    mass: 40
    fixed: true
    pose: {xyz: [1.5, 0.0, 0.35]}
    lift: [-0.25, 0.0, -0.25]
    lift_depth: 0.15
  - {name: wedge, from: triangular_prism}
  - {name: log, from: hex_log}
  - {name: plank, from: lumber_2x4}
goal:
  overturn: crate
