"""Reading a problem: the shapes and their bodies (catalog, slot), object and domain files,
and the problem file that names them, each checked with its file's lines."""
