"""Depth scans -> problem files (``smplan scene``): the seed's perception (002 §2.3) of known
objects and a few features.

    cloud (read, merge) -> plane (ground RANSAC, level) -> cluster -> fit (box, prism,
    cylinder; sdf) -> match (catalog, completion) -> scene (the pipeline) -> writer (problem
    text) -> command (smplan scene: write, validate, picture)

``render`` and ``fixtures`` make depth images of the examples for the tests and benchmarks.
"""
