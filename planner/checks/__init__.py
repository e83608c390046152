"""The independent re-check of a finished design from its plan's numbers alone (trimesh,
numpy, FCL), never from the solver's variables; run after every solve and by
``smplan check``."""
