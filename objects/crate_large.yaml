smplan_object: 1
name: crate_large
description: wooden crate 0.80 x 0.60 x 0.50 m, 25 kg
shape: box
size: [0.80, 0.60, 0.50]
mass: 25
