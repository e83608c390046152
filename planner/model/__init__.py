"""The continuous model of a node (CasADi variables, poses, residuals), the constraint
templates that add residuals to it, and the lever's interval certificate."""
