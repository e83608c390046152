"""smplan: design simple machines (levers, stairs, ramps, bridges) from found objects.

The pipeline, one subpackage per layer; a module imports only from its own layer or below
(``tests/test_layers.py`` walks the imports and holds this order):

- ``core``: errors, tolerances, geometry, intervals, LM, resources, YAML and its reader: no
  smplan concept, so anything may use it.
- ``robots``: robot files and kinematics: read by problems, used by physics and checks alike.
- ``inputs``: catalog, slots, objects, domains, problems: what is read, before anything runs.
- ``physics``: statics, the stroke, collisions, MuJoCo, shared feature geometry: numbers in,
  numbers out, usable by both the solver and the re-check.
- ``model``: the continuous model, constraint templates, the lever's certificate: CasADi
  residuals built on inputs and physics.
- ``search``: grounding, Algorithm 1, node solving: drives the model, knows no re-check.
- ``checks``: the independent re-check from a plan's numbers: sits above the solver so that it
  imports nothing of it (only physics and the shared geometry).
- ``output`` and ``viewer``: plan JSON, executor steps, pictures, the 3-D viewer: read search
  results and the re-check's scene.
- ``api``: one solve, load to plan; ``check_plan`` (the re-check with the executor's, from
  ``output.executor``).
- ``bench`` and ``scan``: batch runs and depth scans, built on the api.
- ``cli``: the command line on top of everything.
"""
__version__ = "0.1.0"
