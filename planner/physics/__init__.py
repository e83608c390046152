"""Physics on numbers: the lever's statics, the whole stroke, collision distances (FCL), the
MuJoCo run of a plan, and the geometry the solver and the re-check share."""
