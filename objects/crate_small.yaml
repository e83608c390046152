smplan_object: 1
name: crate_small
description: wooden crate 0.40 x 0.30 x 0.25 m, 6 kg
shape: box
size: [0.40, 0.30, 0.25]
mass: 6
