# A standard hollow-core cinder block. Its three base choices give heights of 0.20 m (flat),
# 0.22 m (on its side) and 0.44 m (on end): the seed's fulcrum stood 0.44 m high.
smplan_object: 1
name: cinder_block
description: cinder block 0.44 x 0.22 x 0.20 m, 15 kg
shape: box
size: [0.44, 0.22, 0.20]
mass: 15
