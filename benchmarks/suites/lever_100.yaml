# 100 lever jobs for throughput (--jobs 2 against --jobs 1): the Krang 50 kg scene with the
# load's mass swept 20-200 kg and the long plank's length 1.7-3.0 m, two seeds each.
smplan_suite: 1
name: lever-100
timeout: 60
seeds: [0, 1]
jobs:
  - problem: ../../examples/krang_lever_50kg.yaml
    family: lever-mass-length
    sweep:
      objects.load.mass: [20, 40, 60, 80, 100, 120, 140, 160, 180, 200]
      objects.plank_long.size: [[1.7, 0.089, 0.038], [2.0, 0.089, 0.038], [2.5, 0.089, 0.038],
                                [2.75, 0.089, 0.038], [3.0, 0.089, 0.038]]
