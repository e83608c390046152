"""What every layer uses and that knows no smplan concept above it: input errors, the
tolerances, rotations and vectors (numpy or CasADi), interval arithmetic, our
Levenberg–Marquardt, where the built-in files live, YAML with line numbers and the reader
that validates it."""
