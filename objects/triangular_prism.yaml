# A wooden fulcrum wedge: isosceles cross-section 0.30 m base by 0.25 m high, 0.40 m long.
smplan_object: 1
name: triangular_prism
description: triangular prism fulcrum, base 0.30 m, height 0.25 m, length 0.40 m
shape: prism
size: [0.30, 0.25, 0.40]
density: 600
