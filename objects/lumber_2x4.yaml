# Nominal 2-by-4 lumber (actual section 89 x 38 mm); give `size` for the length you have.
smplan_object: 1
name: lumber_2x4
description: 2x4 plank, 0.089 x 0.038 m section, 2.4 m unless sized, pine at 500 kg/m^3
shape: box
size: [2.4, 0.089, 0.038]
density: 500
