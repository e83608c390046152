smplan_object: 1
name: crate_medium
description: wooden crate 0.60 x 0.40 x 0.35 m, 12 kg
shape: box
size: [0.60, 0.40, 0.35]
mass: 12
