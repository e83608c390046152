# Stairs designs for `smplan bench`: the six-crate stairs with the sill swept 0.6-2.0 m and the
# allowed rise 0.25-0.40 m (low sills need fewer crates, high ones none will reach), and the
# seed's two-step stairs, two seeds each.
smplan_suite: 1
name: stairs
timeout: 60
seeds: [0, 1]
jobs:
  - problem: ../../examples/stairs_six_box.yaml
    family: stairs-height-rise
    sweep:
      goal.reach: [{height: 0.6, at: {x: 2.5}}, {height: 1.0, at: {x: 2.5}},
                   {height: 1.4, at: {x: 2.5}}, {height: 2.0, at: {x: 2.5}}]
      goal.max_rise: [0.25, 0.32, 0.40]
  - problem: ../../examples/stairs_two_step_window.yaml
    family: seed-two-step
