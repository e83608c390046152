# Scaling: random lever problems with 2-20 candidate objects (drawn from a few plank lengths
# and block kinds, so classes form), three problems per size; the naive baseline (Algorithm 1
# exactly as seed 002 writes it) runs on the sizes it can finish, side by side in the same run.
smplan_suite: 1
name: scaling
timeout: 60
seeds: [0]
jobs:
  - generate: random_lever
    family: scaling
    params: {n_objects: [2, 4, 6, 8, 10, 12, 14, 16, 18, 20]}
    count: 3
  - generate: random_lever
    family: scaling
    params: {n_objects: [2, 4, 6]}
    count: 3
    variants: [naive]
