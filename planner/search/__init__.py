"""From a problem to a design: grounding the domain's actions, Algorithm 1's search over
them, and solving each node (a failing constant, one LP, or LM with restarts)."""
